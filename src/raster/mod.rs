//! The reference rasterizer backend (GL semantics). Lands separately.

use crate::error::{Error, Result};
use crate::film::Region;
use crate::geometry::Geometry;
use crate::progress::Progress;
use crate::render::{RenderSettings, Rendered};
use crate::scene::Scene;

/// Renders `region` of `scene` the way a GL pipeline does.
pub fn render(
    _scene: &Scene,
    _geometry: &Geometry,
    _settings: &RenderSettings,
    _region: Region,
    _progress: &dyn Progress,
) -> Result<Rendered> {
    Err(Error::Invalid(
        "the raster backend is not implemented yet".into(),
    ))
}
