//! The gallery's "Scene programs" section: every scene of `shaders/` (the
//! built-in ones, or `<--scenes DIR>/shaders/`), whose `[shader]` GLSL
//! runs in glint's ray tracer and rasterizer, next to OpenGL's image of
//! the same source (the GL oracle, when it can run) and the difference
//! ray − OpenGL with the contract's interior figures. Without the oracle
//! the section shows glint's images and says how to enable it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glint::compare::{self, TOLERANCE};
use glint::film::Image;
use glint::image_io::{self, AovSet, WriteOptions};
use glint::scene::{self, EMBEDDED_ROOT, toml::LoadOptions};
use glint::{Backend, PixelSamples, RenderSettings, Rendered, Result, input};

use super::gallery_oracle::{self as oracle, Figures, Oracle};
use super::scenes;

/// Where the section reads and writes.
pub struct Programs<'a> {
    /// The gallery's folder.
    pub out: &'a Path,
    /// `--scenes DIR` (its `shaders/`), or the built-in scenes.
    pub scenes: Option<&'a Path>,
    pub gl_python: Option<&'a Path>,
    pub gl_oracle: Option<&'a Path>,
}

pub(super) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub(super) fn figure(src: &str, alt: &str, caption: &str) -> String {
    format!(
        "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
        esc(src),
        esc(alt),
        caption
    )
}

/// The program scenes: (path that names it, its text).
fn program_scenes(args: &Programs) -> Result<Vec<(PathBuf, String)>> {
    let mut out = Vec::new();
    match args.scenes {
        Some(dir) => {
            let dir = dir.join("shaders");
            let Ok(read) = std::fs::read_dir(&dir) else {
                return Ok(out);
            };
            let mut files: Vec<PathBuf> = read
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "toml"))
                .collect();
            files.sort();
            for p in files {
                let text = std::fs::read_to_string(&p)
                    .map_err(|e| glint::Error::io(&p, "cannot read the scene", e))?;
                out.push((p, text));
            }
        }
        None => {
            for (name, bytes) in scenes::FILES {
                let Some(file) = name.strip_prefix("shaders/") else {
                    continue;
                };
                if file.ends_with(".toml")
                    && !file.contains('/')
                    && let Ok(text) = std::str::from_utf8(bytes)
                {
                    out.push((PathBuf::from(EMBEDDED_ROOT).join(name), text.to_string()));
                }
            }
        }
    }
    Ok(out)
}

/// One column: an image file, or why there is none.
type Column = std::result::Result<String, String>;

struct Program {
    stem: String,
    file: String,
    title: String,
    caption: Option<String>,
    ray: Rendered,
    raster: Column,
    opengl: Column,
    diff: Option<String>,
    /// The oracle's figures: ray tracer, then rasterizer (when it ran).
    figures: Vec<Figures>,
}

/// The section's HTML and the number of images it shows.
pub fn section(args: &Programs, advance: &dyn Fn()) -> Result<(String, usize)> {
    let list = program_scenes(args)?;
    let gl = oracle::find(args.gl_python, args.gl_oracle);
    let mut programs = Vec::new();
    for (path, text) in &list {
        programs.push(one(args, path, text, gl.as_ref().ok())?);
        advance();
    }
    let images = programs
        .iter()
        .map(|p| {
            1 + p.raster.is_ok() as usize + p.opengl.is_ok() as usize + p.diff.is_some() as usize
        })
        .sum();
    Ok((html(&programs, &gl, list.is_empty()), images))
}

/// How many program scenes the section will render (for the progress bar).
pub fn count(args: &Programs) -> usize {
    program_scenes(args).map_or(0, |l| l.len())
}

fn one(args: &Programs, path: &Path, text: &str, gl: Option<&Oracle>) -> Result<Program> {
    let options = LoadOptions {
        embedded: scenes::FILES,
        ..LoadOptions::default()
    };
    let l = scene::toml::parse(text, path, options)?;
    scene::check_values(path, &l.scene)?;
    let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
    let base = l.scene.render.settings();
    let with = |backend| RenderSettings {
        backend,
        raster_samples: PixelSamples::RayTracer,
        ..base.clone()
    };
    let ray = glint::render(&l.scene, &with(Backend::RayTrace))?;
    let rendered = glint::render(&l.scene, &with(Backend::Raster));
    let name = |what: &str| format!("program-{stem}-{what}");
    let write = |file: &str, img: &Image, options: &WriteOptions| -> Result<String> {
        let p = args.out.join(file);
        input::refuse_overwriting(&p)?;
        image_io::write(&p, img, options)?;
        Ok(file.to_string())
    };
    let png = WriteOptions::default();
    write(&format!("{}.png", name("raytrace")), &ray.image, &png)?;
    let raster: Column = match &rendered {
        Ok(r) => Ok(write(&format!("{}.png", name("raster")), &r.image, &png)?),
        Err(e) => Err(format!("the rasterizer refuses it: {e}")),
    };
    let (mut opengl, mut diff, mut figures): (Column, _, _) =
        (Err("needs the OpenGL oracle".into()), None, Vec::new());
    if let Some(gl) = gl {
        let work = args.out.join("opengl").join(&stem);
        let exr = WriteOptions {
            aovs: AovSet {
                triangle: true,
                ..AovSet::default()
            },
            ..WriteOptions::default()
        };
        let _ = std::fs::remove_dir_all(&work);
        let run = || -> std::result::Result<(Vec<Figures>, Image), String> {
            let toml = oracle::write_scene(path, text, &work)?;
            let mut against = vec![work.join("raytrace.exr")];
            image_io::write(&against[0], &ray.image, &exr).map_err(|e| e.to_string())?;
            if let Ok(r) = &rendered {
                against.push(work.join("raster.exr"));
                image_io::write(&against[1], &r.image, &exr).map_err(|e| e.to_string())?;
            }
            let save = work.join("opengl.exr");
            let figures = gl.check(&toml, &against, &save)?;
            let img = image_io::read(&save).map_err(|e| e.to_string())?.image;
            Ok((figures, img))
        };
        match run() {
            Ok((f, img)) => {
                opengl = Ok(write(&format!("{}.png", name("opengl")), &img, &png)?);
                let d = compare::diff_image(&ray.image, &img, TOLERANCE)?;
                diff = Some(write(&format!("{}.png", name("diff")), &d, &png)?);
                figures = f;
            }
            Err(why) => opengl = Err(format!("OpenGL could not render it: {why}")),
        }
    }
    let info = &l.scene.info;
    Ok(Program {
        title: info.title.clone().unwrap_or_else(|| stem.clone()),
        caption: info.caption.clone(),
        stem,
        file: path.display().to_string(),
        ray,
        raster,
        opengl,
        diff,
        figures,
    })
}

fn stats(r: &Rendered, backend: &str) -> String {
    format!(
        "<b>glint {backend}</b><br>{}×{}, {} triangles<br>render {:.1} ms",
        r.image.width,
        r.image.height,
        r.stats.triangles,
        r.stats.render.as_secs_f64() * 1e3
    )
}

fn verdict(f: &Figures, who: &str) -> String {
    format!(
        "{who} − OpenGL: interior max {:.2e}, mean {:.2e} over {} pixels: {}",
        f.interior_max,
        f.interior_mean,
        f.interior,
        if f.pass {
            format!("matches OpenGL (≤ {TOLERANCE:.0e})")
        } else {
            format!("DIFFERS: {}", esc(&f.why))
        }
    )
}

fn note(text: &str) -> String {
    format!("<figure class=\"note\"><p>{text}</p></figure>")
}

fn html(programs: &[Program], gl: &std::result::Result<Oracle, String>, none: bool) -> String {
    let mut h = String::from(
        "<section id=\"programs\">\n<h2>Scene programs: GLSL in glint and in OpenGL</h2>\n",
    );
    h += "<p>Each scene of <code>scenes/shaders/</code> names a GLSL vertex and fragment shader in its \
<code>[shader]</code> table. glint runs the same source in its ray tracer and its rasterizer; the GL oracle \
(<code>tools/gl-oracle/oracle.py</code>, moderngl) runs it in real OpenGL. The difference is ray − OpenGL \
(blue: under the tolerance), with the contract's figures over interior pixels (pixels whose neighbourhood \
shows one triangle in both images).</p>\n";
    match gl {
        Ok(o) => {
            let _ = writeln!(
                h,
                "<p id=\"opengl-status\">OpenGL: {} (<code>{}</code>).</p>",
                esc(&o.renderer),
                esc(&o.script.display().to_string())
            );
        }
        Err(why) => {
            let _ = writeln!(
                h,
                "<p id=\"opengl-status\" class=\"warn\">The OpenGL column needs the GL oracle: {}. To enable it, {}.</p>",
                esc(why),
                esc(oracle::HOW)
            );
        }
    }
    if none {
        h += "<p class=\"warn\">No scene programs: the scenes folder has no <code>shaders/</code> with .toml scenes.</p>\n";
    }
    for p in programs {
        let _ = writeln!(
            h,
            "<div class=\"program\" id=\"program-{}\">\n<h3>{}</h3>",
            esc(&p.stem),
            esc(&p.title)
        );
        if let Some(c) = &p.caption {
            let _ = writeln!(h, "<p>{}</p>", esc(c));
        }
        let _ = writeln!(h, "<p><code>{}</code></p>", esc(&p.file));
        h += "<div class=\"row row4\">\n";
        h += &figure(
            &format!("program-{}-raytrace.png", p.stem),
            &format!("{}, ray traced", p.title),
            &stats(&p.ray, "ray tracer"),
        );
        h += &match &p.raster {
            Ok(src) => figure(
                src,
                &format!("{}, rasterized", p.title),
                "<b>glint rasterizer</b>",
            ),
            Err(why) => note(&format!("<b>glint rasterizer</b>: {}", esc(why))),
        };
        h += &match &p.opengl {
            Ok(src) => figure(
                src,
                &format!("{}, OpenGL", p.title),
                "<b>OpenGL</b> (the oracle), same GLSL",
            ),
            Err(why) => note(&format!("<b>OpenGL</b>: {}", esc(why))),
        };
        let who = ["ray", "raster"];
        let numbers: Vec<String> = p
            .figures
            .iter()
            .zip(who)
            .map(|(f, w)| verdict(f, w))
            .collect();
        h += &match &p.diff {
            Some(src) => figure(
                src,
                &format!("{}, ray − OpenGL", p.title),
                &format!("<b>ray − OpenGL</b><br>{}", numbers.join("<br>")),
            ),
            None => note("<b>ray − OpenGL</b>: no OpenGL image to compare with"),
        };
        h += "</div>\n</div>\n";
    }
    h += "</section>\n";
    h
}
