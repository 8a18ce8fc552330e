//! `glint gallery`: every gallery scene (those built into the binary, or
//! every .toml of `--scenes DIR`), in each of its listed shading models,
//! by both backends, with the ray-vs-raster difference, on one
//! self-contained HTML page (no server, no network).

use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;

use glint::Rendered;
use glint::compare::{self, Comparison, TOLERANCE};
use glint::film::Image;
use glint::image_io::{self, WriteOptions};
use glint::progress::{NoProgress, Progress, Reporter};
use glint::scene::{self, LightKind, Loaded, Scene, toml::LoadOptions};
use glint::{Error, Result, ShadingModel, input};

use super::default::side_by_side;
use super::gallery_programs::{self, Programs, esc, figure};
use super::job::set_threads;
use super::report::check_reporter;
use super::{out, scenes};

/// Options of `glint gallery`.
#[derive(Args, Debug, Clone)]
pub struct GalleryArgs {
    /// Folder for index.html and the images.
    #[arg(long, default_value = "out/gallery")]
    pub out: PathBuf,
    /// Folder of the scenes to show (every .toml in it). Default: the
    /// scenes built into glint (the repository's scenes/ with its meshes),
    /// so that the gallery works from any folder.
    #[arg(long, value_name = "DIR")]
    pub scenes: Option<PathBuf>,
    /// Also write the ray-traced models side by side as `<DIR>/<scene>.png`
    /// for each scene marked `readme = true` (the README's pictures:
    /// `--docs docs`).
    #[arg(long, value_name = "DIR")]
    pub docs: Option<PathBuf>,
    /// The Python that runs the GL oracle, for the scene programs' OpenGL
    /// column (default: $GLINT_GL_PYTHON; neither: no OpenGL column).
    #[arg(long, value_name = "PYTHON")]
    pub gl_python: Option<PathBuf>,
    /// The GL oracle's script (default: $GLINT_GL_ORACLE, else
    /// tools/gl-oracle/oracle.py of the source tree glint was built from).
    #[arg(long, value_name = "ORACLE_PY")]
    pub gl_oracle: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

struct Shot {
    model: ShadingModel,
    ray: Rendered,
    raster: Rendered,
    comparison: Comparison,
}

struct Entry {
    file: String,
    stem: String,
    scene: Scene,
    shots: Vec<Shot>,
    warnings: Vec<String>,
}

fn scene_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let read = std::fs::read_dir(dir).map_err(|e| Error::io(dir, "cannot list the scenes", e))?;
    let mut files: Vec<PathBuf> = read
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(Error::Invalid(format!(
            "{}: holds no .toml scenes",
            dir.display()
        )));
    }
    Ok(files)
}

fn models_of(scene: &Scene) -> Vec<ShadingModel> {
    if scene.info.models.is_empty() {
        vec![scene.render.settings().shading]
    } else {
        scene.info.models.clone()
    }
}

/// The scenes to show: those of `--scenes DIR`, or the built-in ones.
fn load_scenes(args: &GalleryArgs) -> Result<Vec<(PathBuf, Loaded)>> {
    let mut loaded = Vec::new();
    match &args.scenes {
        Some(dir) => {
            for path in scene_files(dir)? {
                let l = scene::load(&path, LoadOptions::default())?;
                loaded.push((path, l));
            }
        }
        None => {
            let options = LoadOptions {
                embedded: scenes::FILES,
                ..LoadOptions::default()
            };
            for (path, text) in scenes::scenes() {
                let l = scene::toml::parse(text, &path, options.clone())?;
                scene::check_values(&path, &l.scene)?;
                loaded.push((path, l));
            }
        }
    }
    Ok(loaded)
}

fn programs_of(args: &GalleryArgs) -> Programs<'_> {
    Programs {
        out: &args.out,
        scenes: args.scenes.as_deref(),
        gl_python: args.gl_python.as_deref(),
        gl_oracle: args.gl_oracle.as_deref(),
    }
}

/// `glint gallery`
pub fn run(args: &GalleryArgs) -> Result<()> {
    let start = Instant::now();
    set_threads(args.threads)?;
    let reporter = Reporter::for_stderr(args.quiet);
    let loaded = load_scenes(args)?;
    let total: usize = loaded
        .iter()
        .map(|(_, l)| models_of(&l.scene).len())
        .sum::<usize>()
        + gallery_programs::count(&programs_of(args));
    reporter.begin("gallery", total as u64);
    let mut entries = Vec::new();
    for (path, l) in loaded {
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let mut warnings = l.warnings.clone();
        let mut seen: HashSet<String> = warnings.iter().cloned().collect();
        let mut shots = Vec::new();
        for model in models_of(&l.scene) {
            let settings = glint::RenderSettings {
                shading: model,
                ..l.scene.render.settings()
            };
            let both = compare::render_both(&l.scene, &settings, None, &NoProgress, TOLERANCE)?;
            let (ray, raster, comparison) = (both.raytrace, both.raster, both.comparison);
            for w in raster.warnings.iter().chain(&ray.warnings) {
                if seen.insert(w.clone()) {
                    warnings.push(w.clone());
                }
            }
            let base = args.out.join(format!("{stem}-{model}"));
            let write = |suffix: &str, img: &Image| {
                let path = PathBuf::from(format!("{}-{suffix}.png", base.display()));
                input::refuse_overwriting(&path)?;
                image_io::write(&path, img, &WriteOptions::default())
            };
            write("raytrace", &ray.image)?;
            write("raster", &raster.image)?;
            write(
                "diff",
                &compare::diff_image(&ray.image, &raster.image, TOLERANCE)?,
            )?;
            shots.push(Shot {
                model,
                ray,
                raster,
                comparison,
            });
            reporter.advance(1);
        }
        if let Some(docs) = args.docs.as_ref().filter(|_| l.scene.info.readme) {
            let images: Vec<Image> = shots.iter().map(|s| s.ray.image.clone()).collect();
            let path = docs.join(format!("{stem}.png"));
            input::refuse_overwriting(&path)?;
            image_io::write(&path, &side_by_side(&images), &WriteOptions::default())?;
        }
        entries.push(Entry {
            file: path.display().to_string(),
            stem,
            scene: l.scene,
            shots,
            warnings,
        });
    }
    let (programs, program_images) =
        gallery_programs::section(&programs_of(args), &|| reporter.advance(1))?;
    reporter.end();
    check_reporter(&reporter)?;
    let html = page(&entries, &programs, start.elapsed().as_secs_f64());
    let index = args.out.join("index.html");
    image_io::write_atomically(&index, |w| {
        use std::io::Write;
        w.write_all(html.as_bytes())
            .map_err(|e| format!("cannot write: {e}"))
    })?;
    let images: usize = entries.iter().map(|e| e.shots.len() * 3).sum::<usize>() + program_images;
    out::err_line(&format!(
        "glint: gallery of {} scenes, {images} images in {:.1} s -> {}",
        entries.len(),
        start.elapsed().as_secs_f64(),
        index.display()
    ))
}

fn caption_of(r: &Rendered, model: ShadingModel, backend: &str, spp: u32) -> String {
    let s = &r.stats;
    format!(
        "<b>{backend}</b>, {model}<br>{}×{}, {spp} spp, {} triangles<br>render {:.1} ms",
        r.image.width,
        r.image.height,
        s.triangles,
        s.render.as_secs_f64() * 1e3
    )
}

fn numbers(c: &Comparison) -> String {
    let mut s = format!(
        "<b>ray − raster</b><br>max {:.2e}, mean {:.2e}<br>RMSE {:.2e}, PSNR {:.1} dB<br>{:.2}% of pixels over {:.0e}",
        c.max_abs,
        c.mean_abs,
        c.rmse,
        c.psnr,
        c.share_over() * 100.0,
        c.tolerance
    );
    if let Some(f) = c.ids {
        let _ = write!(
            s,
            "<br>interior max {:.2e}; triangles differ at {:.3}% of pixels",
            f.interior_max,
            f.differing as f64 / c.pixels.max(1) as f64 * 100.0
        );
    }
    s
}

fn page(entries: &[Entry], programs: &str, seconds: f64) -> String {
    let mut h = String::new();
    h += "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
    h += "<title>glint: the illumination lecture, reproduced</title>\n<style>\n";
    h += "body{font:15px/1.45 system-ui,sans-serif;margin:2em auto;max-width:1400px;padding:0 1em;background:#fafafa;color:#222}\n";
    h += "section{background:#fff;border:1px solid #ddd;border-radius:6px;padding:1em 1.2em;margin:1.5em 0}\n";
    h += "h2{margin:.2em 0}.slide{color:#666;font-style:italic}.row{display:grid;grid-template-columns:repeat(3,minmax(0,1fr));gap:12px;margin:.8em 0}\n";
    h += "figure{margin:0;max-width:100%}figure img{display:block;width:100%;height:auto;border:1px solid #ccc;background:#000}\n";
    h += "figcaption{font-size:13px;color:#444;margin-top:4px}code{background:#eee;padding:0 3px}.warn{color:#a60}\n";
    h += ".row4{grid-template-columns:repeat(4,minmax(0,1fr))}.note{border:1px dashed #ccc;padding:0 .6em;font-size:13px;color:#555}\n";
    h += "#image-check{font-weight:bold}\n</style></head><body>\n";
    h += "<h1>glint: the illumination lecture, reproduced</h1>\n";
    let _ = writeln!(
        h,
        "<p>Every scene of <code>scenes/</code>, rendered by the ray tracer and by the reference rasterizer \
(at the ray tracer's pixel samples, so that anti-aliasing compares like for like), in each of the \
scene's shading models, with the difference image (blue: under {TOLERANCE:.0e}; green to red: over it, \
log scale). The rasterizer casts no shadows and draws area lights as the contract's n×n grid of \
point lights, so shadows and sampled area lights show in the difference. Made by \
<code>glint gallery</code> in {seconds:.1} s. <span id=\"image-check\"></span></p>"
    );
    for e in entries {
        let info = &e.scene.info;
        let title = info.title.clone().unwrap_or_else(|| e.stem.clone());
        let _ = write!(
            h,
            "<section id=\"{}\">\n<h2>{}</h2>\n",
            esc(&e.stem),
            esc(&title)
        );
        if let Some(slide) = &info.slide {
            let _ = writeln!(h, "<p class=\"slide\">Lecture: {}</p>", esc(slide));
        }
        if let Some(c) = &info.caption {
            let _ = writeln!(h, "<p>{}</p>", esc(c));
        }
        let s = &e.scene.render.settings();
        let area = e
            .scene
            .lights
            .iter()
            .any(|l| matches!(l.kind, LightKind::Area { .. }));
        let _ = writeln!(
            h,
            "<p><code>{}</code>: {} triangles, {} lights{}{}</p>",
            esc(&e.file),
            e.scene.triangle_count(),
            e.scene.lights.len(),
            if s.shadows { ", shadows" } else { "" },
            if area { ", area light" } else { "" }
        );
        for w in &e.warnings {
            let _ = writeln!(h, "<p class=\"warn\">warning: {}</p>", esc(w));
        }
        for shot in &e.shots {
            let base = format!("{}-{}", e.stem, shot.model);
            h += "<div class=\"row\">\n";
            h += &figure(
                &format!("{base}-raytrace.png"),
                &format!("{title}, {}, ray traced", shot.model),
                &caption_of(&shot.ray, shot.model, "ray tracer", s.spp),
            );
            h += &figure(
                &format!("{base}-raster.png"),
                &format!("{title}, {}, rasterized", shot.model),
                &caption_of(&shot.raster, shot.model, "rasterizer", s.spp),
            );
            h += &figure(
                &format!("{base}-diff.png"),
                &format!("{title}, {}, difference", shot.model),
                &numbers(&shot.comparison),
            );
            h += "</div>\n";
        }
        h += "</section>\n";
    }
    h += programs;
    h += "<script>\nwindow.addEventListener('load', function () {\n";
    h += "  var imgs = document.images, broken = [];\n";
    h += "  for (var i = 0; i < imgs.length; i++) {\n";
    h += "    if (!imgs[i].complete || imgs[i].naturalWidth === 0) broken.push(imgs[i].getAttribute('src'));\n";
    h += "  }\n  var p = document.getElementById('image-check');\n";
    h += "  p.textContent = broken.length === 0 ? ('all ' + imgs.length + ' images loaded')\n";
    h += "                                     : ('BROKEN images: ' + broken.join(', '));\n";
    h += "  p.style.color = broken.length === 0 ? '#070' : '#c00';\n";
    h += "});\n</script>\n</body></html>\n";
    h
}
