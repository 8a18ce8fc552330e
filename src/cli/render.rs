//! `glint render` and the default render of `glint` with no command.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glint::film::{Image, Region};
use glint::image_io::{self, AovSet, WriteOptions};
use glint::progress::Reporter;
use glint::render::render_region;
use glint::scene::{self, Scene, toml::LoadOptions};
use glint::settings::SceneRender;
use glint::tiles;
use glint::{Backend, Error, Result, ShadingModel};
use glint::{RenderSettings, Rendered};

use crate::RenderArgs;

/// The scene `glint` renders with no arguments.
const DEFAULT_SCENE: &str = include_str!("../../scenes/shading-models.toml");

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
/// backend and AOVs, which only the command line sets.
pub fn settings_from(scene: &Scene, args: &RenderArgs, aovs: AovSet) -> Result<RenderSettings> {
    let command_line = SceneRender {
        width: args.width,
        height: args.height,
        shading: parse_opt(&args.shading)?,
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
        area_sampling: parse_opt(&args.area_sampling)?,
    };
    let mut s = RenderSettings::from_layers(&scene.render, &command_line);
    if let Some(b) = &args.backend {
        s.backend = b.parse::<Backend>().map_err(Error::Invalid)?;
    }
    s.aovs = aovs.needs_aovs();
    s.validate()?;
    Ok(s)
}

fn parse_opt<T: std::str::FromStr<Err = String>>(v: &Option<String>) -> Result<Option<T>> {
    v.as_deref()
        .map(str::parse)
        .transpose()
        .map_err(Error::Invalid)
}

/// Peak resident memory of this process in MiB (Linux; 0 elsewhere).
pub fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<f64>().ok())
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(0.0)
}

pub fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

pub fn default_output(scene: &Path, tile: Option<(u32, u32)>, region: bool) -> PathBuf {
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

/// The region asked for on the command line, and the tile index if any.
/// `--tile I/N` as (I, N).
pub type TileIndex = (u32, u32);

/// The region of `--pixel-bounds`, `--crop-window` or `--tile`, if any.
pub fn region_from(
    args: &RenderArgs,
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

pub fn summary(label: &str, r: &Rendered, out: &Path) -> String {
    let s = &r.stats;
    format!(
        "glint: {label}: {} triangles, build {:.1} ms, render {:.1} ms, {:.2} Mrays/s -> {}",
        s.triangles,
        s.build.as_secs_f64() * 1e3,
        s.render.as_secs_f64() * 1e3,
        s.rays_per_second() / 1e6,
        out.display()
    )
}

pub fn stats_json(settings: &RenderSettings, r: &Rendered, total_ms: f64) -> String {
    let s = &r.stats;
    serde_json::json!({
        "triangles": s.triangles,
        "width": settings.width,
        "height": settings.height,
        "spp": settings.spp,
        "backend": settings.backend.to_string(),
        "shading": settings.shading.to_string(),
        "prepare_ms": s.prepare.as_secs_f64() * 1e3,
        "build_ms": s.build.as_secs_f64() * 1e3,
        "render_ms": s.render.as_secs_f64() * 1e3,
        "total_ms": total_ms,
        "primary_rays": s.samples_shaded(),
        "shadow_rays": s.shadow_rays,
        "mrays_per_s": s.rays_per_second() / 1e6,
        "accel_bytes": s.accel_bytes,
        "geometry_bytes": s.geometry_bytes,
        "peak_rss_mb": peak_rss_mb(),
    })
    .to_string()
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
    pub fn prepare(args: &RenderArgs) -> Result<Job> {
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
        let single = RenderArgs {
            backend: args.backend.clone().filter(|b| b != "both"),
            ..args.clone()
        };
        let settings = settings_from(&loaded.scene, &single, aovs)?;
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

/// `glint render SCENE ...`
pub fn run(args: &RenderArgs) -> Result<()> {
    if args.backend.as_deref() == Some("both") {
        return super::compare::render_both(args);
    }
    let start = Instant::now();
    let job = Job::prepare(args)?;
    let Job {
        reporter,
        aovs,
        settings,
        region,
        output,
        ..
    } = &job;
    let (aovs, region) = (*aovs, *region);
    let rendered = render_region(&job.scene, settings, region, reporter)?;
    for w in &rendered.warnings {
        reporter.say(&format!("glint: warning: {w}"));
    }
    let write = WriteOptions {
        srgb: args.srgb,
        aovs,
        metadata: job.metadata(settings, &args.scene, &rendered),
    };
    image_io::write(output, &rendered.image, &write)?;
    let total_ms = start.elapsed().as_secs_f64() * 1e3;
    if !args.quiet {
        eprintln!(
            "{}",
            summary(&args.scene.display().to_string(), &rendered, output)
        );
    }
    if args.stats {
        println!("{}", stats_json(settings, &rendered, total_ms));
    }
    Ok(())
}

/// `glint` with no command: the embedded default scene in the three
/// shading models, side by side, into out/default.png.
pub fn run_default() -> Result<()> {
    let reporter = Reporter::for_stderr(false);
    let name = Path::new("<embedded>/shading-models.toml");
    let loaded = scene::toml::parse(DEFAULT_SCENE, name, LoadOptions::default())?;
    let mut panels = Vec::new();
    for model in ShadingModel::ALL {
        let settings = RenderSettings {
            shading: model,
            ..loaded.scene.render.settings()
        };
        let r = render_region(&loaded.scene, &settings, None, &reporter)?;
        let out = PathBuf::from("out").join(format!("default-{model}.png"));
        image_io::write(&out, &r.image, &WriteOptions::default())?;
        eprintln!("{}", summary(&format!("default scene, {model}"), &r, &out));
        panels.push(r.image);
    }
    let strip = side_by_side(&panels);
    let out = PathBuf::from("out/default.png");
    image_io::write(&out, &strip, &WriteOptions::default())?;
    println!(
        "wrote {} (flat | gouraud | phong, {}×{} each)",
        out.display(),
        panels[0].width,
        panels[0].height
    );
    Ok(())
}

/// Places whole images of equal height next to each other.
pub fn side_by_side(images: &[Image]) -> Image {
    let h = images[0].height;
    let w: u32 = images.iter().map(|i| i.width).sum();
    let mut out = Image::new(
        w,
        h,
        glint::film::Region::full(w, h),
        glint::Vec3::ZERO,
        false,
    );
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
