//! `glint` with no command: the embedded default scene (the lecture's
//! low-poly sphere) in the three shading models, side by side.

use std::path::{Path, PathBuf};

use glint::film::{Image, Region};
use glint::image_io::{self, WriteOptions};
use glint::progress::Reporter;
use glint::render::render_region;
use glint::scene::toml::{self, LoadOptions};
use glint::{RenderSettings, Result, ShadingModel};

use super::out;
use super::report::{check_reporter, summary};

/// The scene `glint` renders with no arguments.
const DEFAULT_SCENE: &str = include_str!("../../scenes/shading-models.toml");

/// `glint` with no command: the embedded default scene in the three
/// shading models, side by side, into out/default.png.
pub fn run() -> Result<()> {
    let reporter = Reporter::for_stderr(false);
    let name = Path::new("<embedded>/shading-models.toml");
    let loaded = toml::parse(DEFAULT_SCENE, name, LoadOptions::default())?;
    let mut panels = Vec::new();
    for model in ShadingModel::ALL {
        let settings = RenderSettings {
            shading: model,
            ..loaded.scene.render.settings()
        };
        let r = render_region(&loaded.scene, &settings, None, &reporter)?;
        check_reporter(&reporter)?;
        let out = PathBuf::from("out").join(format!("default-{model}.png"));
        image_io::write(&out, &r.image, &WriteOptions::default())?;
        out::err_line(&summary(
            &format!("default scene, {model}"),
            &settings,
            &r,
            &out,
        ))?;
        panels.push(r.image);
    }
    let strip = side_by_side(&panels);
    let out = PathBuf::from("out/default.png");
    image_io::write(&out, &strip, &WriteOptions::default())?;
    out::line(&format!(
        "wrote {} (flat | gouraud | phong, {}×{} each)",
        out.display(),
        panels[0].width,
        panels[0].height
    ))
}

/// Places whole images of equal height next to each other.
pub fn side_by_side(images: &[Image]) -> Image {
    let h = images[0].height;
    let w: u32 = images.iter().map(|i| i.width).sum();
    let mut out = Image::new(w, h, Region::full(w, h), glint::Vec3::ZERO, false);
    let mut x0 = 0;
    for img in images {
        for y in 0..h {
            for x in 0..img.width {
                let i = out.index(x0 + x, y);
                out.rgb[i] = img.pixel(x, y);
            }
        }
        x0 += img.width;
    }
    out
}
