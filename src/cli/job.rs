//! A render asked for on the command line, shared by `glint render` and
//! `glint render --backend both`: the flags that pick the scene, the
//! settings, the region and the output ([`JobArgs`]), and the [`Job`] they
//! make (the scene loaded, the settings layered, the output checked).

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use glint::film::Region;
use glint::image_io::{self, AovSet};
use glint::progress::Reporter;
use glint::scene::{self, Scene, toml::LoadOptions};
use glint::settings::{AreaSampling, Backend, SceneRender, ShadingModel};
use glint::{Error, RenderSettings, Rendered, Result, tiles};

/// `--backend`: one of the two backends, or both of them compared.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendChoice {
    /// The ray tracer (the default).
    Raytrace,
    /// The reference rasterizer.
    Raster,
    /// Both, with their difference image and comparison.
    Both,
}

impl BackendChoice {
    /// The one backend, or `None` for both.
    pub fn backend(self) -> Option<Backend> {
        match self {
            BackendChoice::Raytrace => Some(Backend::RayTrace),
            BackendChoice::Raster => Some(Backend::Raster),
            BackendChoice::Both => None,
        }
    }
}

/// The flags of `glint render` that say what to render and where to;
/// command-line values override the scene's `[render]` table.
#[derive(Args, Debug, Clone, Default)]
pub struct JobArgs {
    /// The scene file (.toml) or glTF model (.glb, .gltf).
    pub scene: PathBuf,
    /// Output image; the extension picks the format (.png or .exr).
    /// Default: out/<scene name>.png.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Which renderer: raytrace (default), raster, or both (writes
    /// <out>-raytrace.<ext>, <out>-raster.<ext> and <out>-diff.png and
    /// prints their comparison; at spp > 1 the rasterizer then takes the
    /// ray tracer's samples instead of one per pixel).
    #[arg(long, value_enum)]
    pub backend: Option<BackendChoice>,
    /// Shading model: flat, gouraud or phong.
    #[arg(long, value_enum)]
    pub shading: Option<ShadingModel>,
    /// Image width in pixels.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels.
    #[arg(long)]
    pub height: Option<u32>,
    /// Ray tracer samples per pixel (1 = the pixel centre).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Seed of every random number (area-light and pixel samples).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Cast shadow rays (ray tracer).
    #[arg(long, overrides_with = "no_shadows")]
    pub shadows: bool,
    /// Do not cast shadow rays, whatever the scene says.
    #[arg(long)]
    pub no_shadows: bool,
    /// Ray tracer area lights: auto (grid without shadows, jittered with),
    /// grid (the rasterizer's n×n cell centres) or jittered.
    #[arg(long, value_enum)]
    pub area_sampling: Option<AreaSampling>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress, no summary; errors only.
    #[arg(short, long)]
    pub quiet: bool,
    /// EXR AOV channels, comma-separated: depth (Z), normal (N.X/N.Y/N.Z),
    /// albedo (Albedo.R/G/B), triangle (TriangleID).
    #[arg(long, value_name = "LIST")]
    pub aov: Option<String>,
    /// Let glTF buffers be read from outside the model's folder.
    #[arg(long)]
    pub allow_outside_files: bool,
    /// Render only pixels x0..x1, y0..y1 (x1, y1 exclusive) into an EXR
    /// whose data window is the region.
    #[arg(long, value_name = "X0,X1,Y0,Y1", conflicts_with_all = ["crop_window", "tile"])]
    pub pixel_bounds: Option<String>,
    /// Render only a window given as fractions of the image (as pbrt).
    #[arg(long, value_name = "X0,X1,Y0,Y1", conflicts_with = "tile")]
    pub crop_window: Option<String>,
    /// Render tile I of N (I from 0): the band of rows floor(I·H/N) ..
    /// floor((I+1)·H/N), for array jobs (--tile $SLURM_ARRAY_TASK_ID/N).
    #[arg(long, value_name = "I/N")]
    pub tile: Option<String>,
}

/// Sets the global thread count once.
pub fn set_threads(threads: Option<usize>) -> Result<()> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(Error::Invalid("--threads must be at least 1".into()));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .map_err(|e| Error::Invalid(format!("cannot start {n} threads: {e}")))?;
    }
    Ok(())
}

/// The settings of a render: built-in defaults < the scene's `[render]`
/// table < the command line ([`RenderSettings::from_layers`]), plus the
/// backend (the ray tracer for `both`) and AOVs, which only the command
/// line sets.
pub fn settings_from(scene: &Scene, args: &JobArgs, aovs: AovSet) -> Result<RenderSettings> {
    let command_line = SceneRender {
        width: args.width,
        height: args.height,
        shading: args.shading,
        spp: args.spp,
        background: None,
        shadows: if args.no_shadows {
            Some(false)
        } else if args.shadows {
            Some(true)
        } else {
            None
        },
        seed: args.seed,
        area_sampling: args.area_sampling,
        texture_filter: None,
    };
    let mut s = RenderSettings::from_layers(&scene.render, &command_line);
    if let Some(b) = args.backend.and_then(BackendChoice::backend) {
        s.backend = b;
    }
    s.aovs = aovs.needs_aovs();
    s.validate()?;
    Ok(s)
}

/// True when `a` and `b` name the same existing file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// Refuses an output file that is the scene file itself.
pub fn refuse_overwriting(scene: &Path, output: &Path) -> Result<()> {
    if same_file(scene, output) {
        return Err(Error::Invalid(format!(
            "{}: the output would overwrite the input scene",
            output.display()
        )));
    }
    Ok(())
}

/// `out/<scene>.png`, `out/<scene>.region.exr` or
/// `out/<scene>.tile-I-of-N.exr`.
pub fn default_output(scene: &Path, tile: Option<TileIndex>, region: bool) -> PathBuf {
    let stem = scene
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "render".into());
    let name = match (tile, region) {
        (Some((i, n)), _) => format!("{stem}.tile-{i}-of-{n}.exr"),
        (None, true) => format!("{stem}.region.exr"),
        (None, false) => format!("{stem}.png"),
    };
    PathBuf::from("out").join(name)
}

/// `--tile I/N` as (I, N).
pub type TileIndex = (u32, u32);

/// The region of `--pixel-bounds`, `--crop-window` or `--tile`, if any,
/// and the tile index.
pub fn region_from(
    args: &JobArgs,
    s: &RenderSettings,
) -> Result<(Option<Region>, Option<TileIndex>)> {
    if let Some(b) = &args.pixel_bounds {
        return Ok((Some(tiles::parse_pixel_bounds(b, s.width, s.height)?), None));
    }
    if let Some(c) = &args.crop_window {
        return Ok((Some(tiles::parse_crop_window(c, s.width, s.height)?), None));
    }
    if let Some(t) = &args.tile {
        let (i, n) = tiles::parse_tile(t)?;
        return Ok((
            Some(tiles::tile_region(i, n, s.width, s.height)?),
            Some((i, n)),
        ));
    }
    Ok((None, None))
}

/// Header attributes that record how an image was made. The render time
/// is recorded only for a region (a farm tile), so that a whole render's
/// file is the same bytes every time.
pub fn metadata(settings: &RenderSettings, scene: &Path, r: &Rendered) -> Vec<(String, String)> {
    let mut m: Vec<(String, String)> = vec![
        ("scene".into(), scene.display().to_string()),
        ("backend".into(), settings.backend.to_string()),
        ("shading".into(), settings.shading.to_string()),
        ("spp".into(), settings.spp.to_string()),
        ("seed".into(), settings.seed.to_string()),
        ("shadows".into(), settings.shadows.to_string()),
    ];
    let full = Region::full(settings.width, settings.height);
    if r.image.region != full {
        m.push((
            "render_ms".into(),
            format!("{:.3}", r.stats.render.as_secs_f64() * 1e3),
        ));
    }
    m
}

/// A render asked for on the command line: the scene loaded, the
/// settings with the command line's overrides, the region and the output.
pub struct Job {
    /// Progress and messages on stderr.
    pub reporter: Reporter,
    /// AOV channels asked for.
    pub aovs: AovSet,
    /// The loaded scene.
    pub scene: Scene,
    /// The settings to render with (backend `both` reads as the default).
    pub settings: RenderSettings,
    /// The region, for `--pixel-bounds`, `--crop-window` or `--tile`.
    pub region: Option<Region>,
    /// `--tile I/N`.
    pub tile: Option<TileIndex>,
    /// The output file.
    pub output: PathBuf,
}

impl Job {
    /// Reads `args`: threads, AOVs, the scene (printing its warnings), the
    /// settings, the region and the output file, refusing an output that
    /// is the input.
    pub fn prepare(args: &JobArgs) -> Result<Job> {
        set_threads(args.threads)?;
        let aovs = match &args.aov {
            Some(list) => AovSet::parse(list).map_err(Error::Invalid)?,
            None => AovSet::default(),
        };
        let reporter = Reporter::for_stderr(args.quiet);
        let options = LoadOptions {
            gltf: scene::gltf::GltfOptions {
                allow_outside_files: args.allow_outside_files,
            },
            ..LoadOptions::default()
        };
        if let Some(o) = &args.output {
            image_io::Format::of(o)?;
            refuse_overwriting(&args.scene, o)?;
        }
        let loaded = scene::load(&args.scene, options)?;
        for w in &loaded.warnings {
            reporter.say(&format!("glint: warning: {w}"));
        }
        let settings = settings_from(&loaded.scene, args, aovs)?;
        let (region, tile) = region_from(args, &settings)?;
        let output = args
            .output
            .clone()
            .unwrap_or_else(|| default_output(&args.scene, tile, region.is_some()));
        Ok(Job {
            reporter,
            aovs,
            scene: loaded.scene,
            settings,
            region,
            tile,
            output,
        })
    }

    /// The header settings of an image this job rendered.
    pub fn metadata(
        &self,
        settings: &RenderSettings,
        scene: &Path,
        r: &Rendered,
    ) -> Vec<(String, String)> {
        let mut meta = metadata(settings, scene, r);
        if let Some((i, n)) = self.tile {
            meta.push(("tile".into(), format!("{i}/{n}")));
        }
        meta
    }
}
