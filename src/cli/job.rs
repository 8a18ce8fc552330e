//! A render asked for on the command line, shared by `glint render` and
//! `glint render --backend both`: the flags that pick the scene, the
//! settings, the region and the output ([`JobArgs`]), and the [`Job`] they
//! make: the scene loaded (with `--set` values), the settings layered, and
//! everything that can be checked checked before the render starts
//! ([`Job::reserve`]): the outputs are not inputs, their folders can take
//! them, the memory suffices, the cost is within the limit.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use glint::film::Region;
use glint::image_io::{self, AovSet, WriteOptions};
use glint::limits::{
    self, COST_PER_SECOND_PER_THREAD, MAX_RENDER_COST, MAX_SIDE, MAX_SPP, max_threads,
};
use glint::output::OutputFile;
use glint::progress::Reporter;
use glint::scene::{self, LightKind, Scene, toml::LoadOptions, toml::Override};
use glint::settings::{AreaSampling, Backend, MAX_EXPOSURE, SceneRender, ShadingModel};
use glint::{Error, RenderSettings, Rendered, Result, input, tiles};

use super::report::show_warnings;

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
    /// Exposure in stops: the colour film is scaled by 2^EV before it is
    /// written (PNG and EXR alike; glint's extension, as `[render]
    /// exposure`).
    #[arg(long, value_name = "EV", allow_negative_numbers = true)]
    pub exposure: Option<f32>,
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
    /// Set a scene value, as the scene file would (repeatable):
    /// --set render.spp=64, --set camera.fov_y=30,
    /// --set 'lights[0].diffuse=[1,0,0]'. The value is TOML (a bare word
    /// is a string). File < --set < the dedicated flags (--spp, ...).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Start a render whose estimated cost is over the limit (pixels × spp
    /// × (1 + light samples), doubled with shadows, over 2^40).
    #[arg(long)]
    pub force: bool,
}

/// Sets the global thread count once: 1 ..= [`max_threads`].
pub fn set_threads(threads: Option<usize>) -> Result<()> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(Error::Invalid("--threads must be at least 1".into()));
        }
        let max = max_threads();
        if n > max {
            return Err(Error::Invalid(format!(
                "--threads {n} is over the limit of {max} on this machine ({} per core, at most {})",
                limits::THREADS_PER_CORE,
                limits::MAX_THREADS
            )));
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
    // The flags' limits are the scene file's, with the same words.
    let range = |flag: &str, v: Option<u32>, max: u32| match v {
        Some(v) if v == 0 || v > max => Err(Error::Invalid(format!(
            "{flag} {v} is out of range: it must be in 1..={max}"
        ))),
        _ => Ok(()),
    };
    range("--width", args.width, MAX_SIDE)?;
    range("--height", args.height, MAX_SIDE)?;
    range("--spp", args.spp, MAX_SPP)?;
    if let Some(ev) = args
        .exposure
        .filter(|ev| !ev.is_finite() || ev.abs() > MAX_EXPOSURE)
    {
        return Err(Error::Invalid(format!(
            "--exposure {ev} is out of range: it must be a number of stops in -{MAX_EXPOSURE}..={MAX_EXPOSURE}"
        )));
    }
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
        exposure: args.exposure,
    };
    let mut s = RenderSettings::from_layers(&scene.render, &command_line);
    if let Some(b) = args.backend.and_then(BackendChoice::backend) {
        s.backend = b;
    }
    s.aovs = aovs.needs_aovs();
    s.validate()?;
    Ok(s)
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
    if settings.exposure != 0.0 {
        m.push(("exposure".into(), settings.exposure.to_string()));
    }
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
    /// `--force`.
    pub force: bool,
}

impl Job {
    /// Reads `args`: threads, AOVs, the output's format (AOVs need an
    /// EXR), the `--set` values, the scene (printing its warnings), the
    /// settings, the region and the output file.
    pub fn prepare(args: &JobArgs) -> Result<Job> {
        set_threads(args.threads)?;
        let aovs = match &args.aov {
            Some(list) => AovSet::parse(list).map_err(Error::Invalid)?,
            None => AovSet::default(),
        };
        let reporter = Reporter::for_stderr(args.quiet);
        if let Some(o) = &args.output {
            image_io::check_output(
                o,
                &WriteOptions {
                    aovs,
                    ..WriteOptions::default()
                },
            )?;
        }
        let options = LoadOptions {
            gltf: scene::gltf::GltfOptions {
                allow_outside_files: args.allow_outside_files,
            },
            overrides: Override::parse_all(&args.set).map_err(Error::Invalid)?,
            ..LoadOptions::default()
        };
        let loaded = scene::load(&args.scene, options)?;
        show_warnings(&reporter, &loaded.warnings)?;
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
            force: args.force,
        })
    }

    /// The region rendered: `--pixel-bounds` and the like, or the whole image.
    pub fn region(&self) -> Region {
        self.region
            .unwrap_or(Region::full(self.settings.width, self.settings.height))
    }

    /// Everything that can be checked before rendering, for `renders`
    /// renders (2 for `both`) written to `outputs` (each checked as an
    /// output for these AOVs): no output is an input (the scene, a model,
    /// a buffer: through any link), the memory suffices, the cost is
    /// within [`MAX_RENDER_COST`] (or `--force`; an estimate is printed
    /// when it will take over a minute); the outputs' temporary files are
    /// made first, so a folder that cannot take them fails now.
    pub fn reserve(&self, outputs: &[(PathBuf, AovSet)], renders: u64) -> Result<Vec<OutputFile>> {
        for (o, aovs) in outputs {
            image_io::check_output(
                o,
                &WriteOptions {
                    aovs: *aovs,
                    ..WriteOptions::default()
                },
            )?;
            input::refuse_overwriting(o)?;
        }
        let reserved = outputs
            .iter()
            .map(|(o, _)| OutputFile::create(o))
            .collect::<Result<Vec<_>>>()?;
        let s = &self.settings;
        let pixels = self.region().pixel_count() as u64;
        let tris = self.scene.triangle_count() as u64;
        let film = limits::render_bytes(0, pixels, s.aovs);
        let mut need = limits::render_bytes(tris, pixels, s.aovs)
            + film * (renders - 1)
            + if renders > 1 { 26 * pixels } else { 0 };
        for (o, aovs) in outputs {
            let exr = image_io::Format::of(o)? == image_io::Format::Exr;
            need += pixels * limits::output_bytes_per_pixel(exr, aovs.needs_aovs(), aovs.triangle);
        }
        limits::check_memory(
            need,
            &format!("the render ({tris} triangles, {pixels} pixels)"),
        )
        .map_err(Error::Invalid)?;
        self.check_cost(renders)?;
        Ok(reserved)
    }

    /// Refuses a render over [`MAX_RENDER_COST`] unless `--force`, and
    /// prints an estimate before one that will take over a minute.
    fn check_cost(&self, renders: u64) -> Result<()> {
        let s = &self.settings;
        let light_samples: u64 = self
            .scene
            .lights
            .iter()
            .map(|l| match l.kind {
                LightKind::Area { samples, .. } => {
                    let n = (samples as f64).sqrt().ceil() as u64;
                    (n * n).max(samples as u64)
                }
                _ => 1,
            })
            .sum();
        let pixels = self.region().pixel_count() as u64;
        let cost = limits::render_cost(pixels, s.spp as u64, light_samples, s.shadows)
            .saturating_mul(renders);
        let threads = rayon::current_num_threads().max(1);
        let seconds = cost as f64 / (COST_PER_SECOND_PER_THREAD * threads as f64);
        let when = show_duration(seconds);
        if cost > MAX_RENDER_COST && !self.force {
            return Err(Error::Invalid(format!(
                "the render would cost {cost} light samples (pixels {pixels} × spp {} × (1 + {light_samples} light samples){}), about {when} on {threads} threads: over the limit of 2^40 = {MAX_RENDER_COST}; give --force to start it anyway",
                s.spp,
                if s.shadows { " × 2 for shadows" } else { "" }
            )));
        }
        if seconds > 60.0 {
            self.reporter.say(&format!(
                "glint: estimate: {cost} light samples, about {when} on {threads} threads"
            ));
        }
        Ok(())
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

/// `42 s`, `3.5 min`, `2.1 h`, `12 days`, `3.0e4 years`.
pub fn show_duration(seconds: f64) -> String {
    if seconds < 90.0 {
        format!("{seconds:.0} s")
    } else if seconds < 5400.0 {
        format!("{:.1} min", seconds / 60.0)
    } else if seconds < 3.0 * 86400.0 {
        format!("{:.1} h", seconds / 3600.0)
    } else if seconds < 365.0 * 86400.0 {
        format!("{:.0} days", seconds / 86400.0)
    } else {
        format!("{:.1e} years", seconds / (365.25 * 86400.0))
    }
}
