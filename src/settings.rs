//! How to render: the settings, the backend choice, the shading model, area
//! sampling and the rasterizer's pixel samples.
//!
//! A leaf: nothing here imports the rest of the crate, so every stage can
//! read the settings without depending on the stage that dispatches them.
//! How the built-in defaults, a scene's `[render]` table ([`SceneRender`])
//! and the command line combine is [`RenderSettings::from_layers`]
//! (docs/conventions.md, "Settings precedence").
//!
//! The names of the enums in scene files and on the command line come from
//! one place, their [`clap::ValueEnum`] derive; [`FromStr`] and
//! [`fmt::Display`] are made from it.

use std::fmt;
use std::str::FromStr;

use clap::ValueEnum;
use glam::Vec3;

use crate::limits::{MAX_PIXELS, MAX_SPP};

/// Which renderer finds what each pixel sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, ValueEnum)]
pub enum Backend {
    /// Primary rays through a BVH (the default).
    #[default]
    #[value(name = "raytrace")]
    RayTrace,
    /// The reference GL-style rasterizer.
    Raster,
}

/// Where the illumination equation is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, ValueEnum)]
pub enum ShadingModel {
    /// Once per triangle, face normal.
    Flat,
    /// Once per vertex, colours interpolated.
    Gouraud,
    /// Once per sample, normals interpolated.
    #[default]
    Phong,
}

impl ShadingModel {
    /// All three, in the lecture's order.
    pub const ALL: [ShadingModel; 3] = [
        ShadingModel::Flat,
        ShadingModel::Gouraud,
        ShadingModel::Phong,
    ];
}

/// How an area light's rectangle becomes point samples (scene key
/// `area_sampling`, `--area-sampling`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, ValueEnum)]
pub enum AreaSampling {
    /// `grid` without shadows, `jittered` with them (the default): with no
    /// visibility to sample, the cell-centre grid is the noise-free
    /// estimate (and the rasterizer's, so the backends agree); with
    /// shadows, jitter turns the grid's banded shadows into soft ones.
    #[default]
    Auto,
    /// The n×n grid of cell centres, n = ceil(sqrt(samples)).
    Grid,
    /// `samples` stratified points per shading point, jittered by a hash
    /// of the seed and the shading point.
    Jittered,
}

impl AreaSampling {
    /// `Auto` made concrete for a render with or without `shadows`: `Grid`
    /// or `Jittered` (the others are themselves). The shading core is
    /// given only resolved values.
    pub fn resolve(self, shadows: bool) -> AreaSampling {
        match (self, shadows) {
            (AreaSampling::Auto, false) => AreaSampling::Grid,
            (AreaSampling::Auto, true) => AreaSampling::Jittered,
            (other, _) => other,
        }
    }
}

/// How textures are filtered (scene key `texture_filter`;
/// docs/conventions.md, "Texture rules"). The same two modes as
/// `texture::Filter`, kept here so that this module stays a leaf; the
/// scene module converts ([`crate::scene::texture_filter`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, ValueEnum)]
pub enum TextureFilter {
    /// Trilinear over a mip chain, the level of detail from the UV
    /// footprint: the default for stills.
    #[default]
    Mipmapped,
    /// Level 0 only, bilinear (or NEAREST where a sampler asks): the
    /// cross-check mode.
    Bilinear,
}

/// Where the rasterizer samples each pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PixelSamples {
    /// Once, at the centre, as GL does (the backend's behaviour: the
    /// scene's `spp` is the ray tracer's and is ignored with a warning).
    #[default]
    Centre,
    /// The ray tracer's `spp` samples, at its very positions
    /// (`camera::FilmMap::sample`), averaged as it averages them: an
    /// anti-aliased image to compare with the ray tracer's.
    RayTracer,
}

impl PixelSamples {
    /// Samples per pixel the rasterizer takes when the ray tracer takes `spp`.
    pub fn count(self, spp: u32) -> u32 {
        match self {
            PixelSamples::Centre => 1,
            PixelSamples::RayTracer => spp.max(1),
        }
    }
}

/// Parses `s` as one of `T`'s names, or says which names there are:
/// `unknown shading model "toon" (expected "flat", "gouraud" or "phong")`.
pub fn parse_name<T: ValueEnum>(s: &str, what: &str) -> Result<T, String> {
    T::from_str(s, false).map_err(|_| {
        let names: Vec<String> = T::value_variants()
            .iter()
            .filter_map(|v| v.to_possible_value())
            .map(|p| format!("\"{}\"", p.get_name()))
            .collect();
        let expected = match names.split_last() {
            Some((last, [])) => last.clone(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        };
        format!("unknown {what} \"{s}\" (expected {expected})")
    })
}

/// [`fmt::Display`] and [`FromStr`] from the [`ValueEnum`] names.
macro_rules! named {
    ($t:ty, $what:literal) => {
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                let name = self.to_possible_value().expect("no variant is skipped");
                f.write_str(name.get_name())
            }
        }

        impl FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                parse_name(s, $what)
            }
        }
    };
}

named!(Backend, "backend");
named!(ShadingModel, "shading model");
named!(AreaSampling, "area sampling");
named!(TextureFilter, "texture filter");

/// How to render. [`RenderSettings::from_layers`] makes one from the
/// built-in defaults, a scene's `[render]` table and the command line.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Flat, Gouraud or Phong.
    pub shading: ShadingModel,
    /// Ray tracer samples per pixel (1 = the pixel centre).
    pub spp: u32,
    /// Colour where no triangle is seen.
    pub background: Vec3,
    /// Ray tracer: cast shadow rays toward every light.
    pub shadows: bool,
    /// Seed of every random number of the render.
    pub seed: u64,
    /// Which backend renders.
    pub backend: Backend,
    /// Compute the depth, normal and albedo AOVs.
    pub aovs: bool,
    /// How the ray tracer splits area lights into points.
    pub area_sampling: AreaSampling,
    /// How textures are filtered.
    pub texture_filter: TextureFilter,
    /// Where the rasterizer samples each pixel: once at its centre (as GL
    /// does, the default) or at the ray tracer's `spp` sample positions
    /// (to compare anti-aliased images like for like).
    pub raster_samples: PixelSamples,
    /// Exposure in stops (glint's extension, `[render] exposure`,
    /// `--exposure EV`): the finished colour film is scaled by 2^EV, before
    /// any encoding, in every output (PNG and EXR; the AOVs are not
    /// scaled). 0 leaves the film as rendered.
    pub exposure: f32,
    /// Keep the triangle each pixel's sample 0 sees ([`Image::triangle`](crate::film::Image::triangle):
    /// the EXR `triangle` channel, the comparisons' edge masks). Default
    /// on; off, the ray tracer neither allocates nor writes it (the
    /// image's `triangle` is then empty): `glint render` turns it off
    /// when no output holds it.
    pub triangle_ids: bool,
}

/// The largest exposure, in stops either way (2^20 ≈ 10^6).
pub const MAX_EXPOSURE: f32 = 20.0;

impl Default for RenderSettings {
    /// The scene format's defaults: 640×480, Phong, 1 spp, black, no shadows.
    fn default() -> Self {
        RenderSettings {
            width: 640,
            height: 480,
            shading: ShadingModel::Phong,
            spp: 1,
            background: Vec3::ZERO,
            shadows: false,
            seed: 0,
            backend: Backend::RayTrace,
            aovs: false,
            area_sampling: AreaSampling::Auto,
            texture_filter: TextureFilter::Mipmapped,
            raster_samples: PixelSamples::Centre,
            exposure: 0.0,
            triangle_ids: true,
        }
    }
}

/// What a scene's `[render]` table says, key by key; `None` where it says
/// nothing. The command line's overrides of the same keys have the same
/// shape. Backend, AOVs and raster samples are not scene keys.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneRender {
    /// `width`.
    pub width: Option<u32>,
    /// `height`.
    pub height: Option<u32>,
    /// `shading`.
    pub shading: Option<ShadingModel>,
    /// `spp`.
    pub spp: Option<u32>,
    /// `background`.
    pub background: Option<Vec3>,
    /// `shadows`.
    pub shadows: Option<bool>,
    /// `seed`.
    pub seed: Option<u64>,
    /// `area_sampling`.
    pub area_sampling: Option<AreaSampling>,
    /// `texture_filter`.
    pub texture_filter: Option<TextureFilter>,
    /// `exposure` (glint's extension).
    pub exposure: Option<f32>,
}

impl SceneRender {
    /// The settings this table alone gives:
    /// [`RenderSettings::from_layers`] with no command line.
    pub fn settings(&self) -> RenderSettings {
        RenderSettings::from_layers(self, &SceneRender::default())
    }
}

impl RenderSettings {
    /// **Settings precedence**, the one rule: each setting is the command
    /// line's value where it gives one, else the scene's `[render]` value
    /// where it gives one, else the built-in default
    /// ([`RenderSettings::default`]): defaults < scene < command line.
    /// The keys a scene cannot set (backend, AOVs, raster samples) are the
    /// defaults here, for the caller to set. docs/conventions.md, "Settings
    /// precedence".
    pub fn from_layers(scene: &SceneRender, command_line: &SceneRender) -> RenderSettings {
        let d = RenderSettings::default();
        let (s, c) = (scene, command_line);
        RenderSettings {
            width: c.width.or(s.width).unwrap_or(d.width),
            height: c.height.or(s.height).unwrap_or(d.height),
            shading: c.shading.or(s.shading).unwrap_or(d.shading),
            spp: c.spp.or(s.spp).unwrap_or(d.spp),
            background: c.background.or(s.background).unwrap_or(d.background),
            shadows: c.shadows.or(s.shadows).unwrap_or(d.shadows),
            seed: c.seed.or(s.seed).unwrap_or(d.seed),
            area_sampling: c
                .area_sampling
                .or(s.area_sampling)
                .unwrap_or(d.area_sampling),
            texture_filter: c
                .texture_filter
                .or(s.texture_filter)
                .unwrap_or(d.texture_filter),
            exposure: c.exposure.or(s.exposure).unwrap_or(d.exposure),
            ..d
        }
    }
}

/// Why settings cannot be rendered: one line for the user.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InvalidSettings(pub String);

impl fmt::Display for InvalidSettings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl RenderSettings {
    /// Refuses sizes and counts glint cannot render.
    pub fn validate(&self) -> Result<(), InvalidSettings> {
        if self.width == 0 || self.height == 0 {
            return Err(InvalidSettings(format!(
                "image size {}×{} is empty: width and height must be at least 1",
                self.width, self.height
            )));
        }
        let pixels = self.width as u64 * self.height as u64;
        if pixels > MAX_PIXELS {
            return Err(InvalidSettings(format!(
                "image size {}×{} = {pixels} pixels is over the limit of {MAX_PIXELS} (2^28)",
                self.width, self.height
            )));
        }
        if self.spp == 0 || self.spp > MAX_SPP {
            return Err(InvalidSettings(format!(
                "spp = {} is out of range: it must be in 1..={MAX_SPP}",
                self.spp
            )));
        }
        if !self.exposure.is_finite() || self.exposure.abs() > MAX_EXPOSURE {
            return Err(InvalidSettings(format!(
                "exposure = {} is out of range: it must be a number of stops in -{MAX_EXPOSURE}..={MAX_EXPOSURE}",
                self.exposure
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_errors_list_them() {
        for m in ShadingModel::ALL {
            assert_eq!(m.to_string().parse::<ShadingModel>(), Ok(m));
        }
        assert_eq!(Backend::RayTrace.to_string(), "raytrace");
        assert_eq!("raster".parse::<Backend>(), Ok(Backend::Raster));
        assert_eq!(
            "toon".parse::<ShadingModel>(),
            Err(
                "unknown shading model \"toon\" (expected \"flat\", \"gouraud\" or \"phong\")"
                    .into()
            )
        );
        assert_eq!(
            "gl".parse::<Backend>(),
            Err("unknown backend \"gl\" (expected \"raytrace\" or \"raster\")".into())
        );
        assert_eq!(
            "x".parse::<AreaSampling>(),
            Err("unknown area sampling \"x\" (expected \"auto\", \"grid\" or \"jittered\")".into())
        );
        assert!(
            "Phong".parse::<ShadingModel>().is_err(),
            "names are case-sensitive"
        );
    }

    #[test]
    fn command_line_over_scene_over_defaults() {
        let scene = SceneRender {
            width: Some(100),
            height: Some(50),
            spp: Some(4),
            shadows: Some(true),
            ..SceneRender::default()
        };
        let cli = SceneRender {
            width: Some(7),
            shadows: Some(false),
            seed: Some(9),
            ..SceneRender::default()
        };
        let s = RenderSettings::from_layers(&scene, &cli);
        assert_eq!(
            (s.width, s.height, s.spp, s.shadows, s.seed),
            (7, 50, 4, false, 9)
        );
        assert_eq!(s.shading, ShadingModel::Phong);
        assert_eq!((s.background, s.backend), (Vec3::ZERO, Backend::RayTrace));
        assert_eq!(SceneRender::default().settings(), RenderSettings::default());
    }

    #[test]
    fn auto_resolves_by_shadows() {
        assert_eq!(AreaSampling::Auto.resolve(false), AreaSampling::Grid);
        assert_eq!(AreaSampling::Auto.resolve(true), AreaSampling::Jittered);
        assert_eq!(AreaSampling::Grid.resolve(true), AreaSampling::Grid);
        assert_eq!(
            AreaSampling::Jittered.resolve(false),
            AreaSampling::Jittered
        );
    }
}
