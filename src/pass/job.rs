//! What a backend is given ([`Job`]) and what it says it will do with the
//! settings ([`Plan`]).

use crate::camera::{FilmMap, SamplePattern};
use crate::film::Region;
use crate::geometry::Geometry;
use crate::progress::Progress;
use crate::settings::AreaSampling;
use crate::shading::LodRule;

use super::ShadingPass;

/// How a backend honours the settings, decided before the render: the
/// dispatcher builds the shading pass from it. Each backend has a `plan`
/// function that makes one from the settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Whether shadow rays are cast (the ray tracer with `shadows`).
    pub shadows: bool,
    /// How area lights become points (already [resolved](AreaSampling::resolve)).
    pub area_sampling: AreaSampling,
    /// Where each pixel is sampled.
    pub pattern: SamplePattern,
    /// Where a mipmapped texture lookup's level of detail comes from.
    pub texture_lod: LodRule,
    /// Settings the backend will not honour, for the user.
    pub warnings: Vec<String>,
    /// The backend writes every pixel of its region (the image need not
    /// be filled with the background first).
    pub writes_every_pixel: bool,
}

/// Everything a backend needs to fill its region of the film, and nothing
/// more: the geometry, the camera's pixel mapping, the region, the sample
/// pattern, the shading pass and progress. (No scene, no settings: what
/// they say is in these.)
#[derive(Clone, Copy)]
pub struct Job<'a> {
    pass: &'a ShadingPass<'a>,
    region: Region,
    progress: &'a dyn Progress,
}

impl<'a> Job<'a> {
    /// The job of filling `region` through `pass`, reporting to `progress`.
    pub fn new(pass: &'a ShadingPass<'a>, region: Region, progress: &'a dyn Progress) -> Self {
        Job {
            pass,
            region,
            progress,
        }
    }

    /// The world-space geometry (the shading pass's).
    #[inline]
    pub fn geometry(&self) -> &'a Geometry {
        self.pass.shader().geometry
    }

    /// The camera over the whole film.
    #[inline]
    pub fn film(&self) -> &'a FilmMap {
        self.pass.film()
    }

    /// Where each pixel is sampled.
    #[inline]
    pub fn pattern(&self) -> SamplePattern {
        self.pass.pattern()
    }

    /// The pixels to fill.
    #[inline]
    pub fn region(&self) -> Region {
        self.region
    }

    /// The shading pass records go through.
    #[inline]
    pub fn pass(&self) -> &'a ShadingPass<'a> {
        self.pass
    }

    /// Where progress goes.
    #[inline]
    pub fn progress(&self) -> &'a dyn Progress {
        self.progress
    }
}
