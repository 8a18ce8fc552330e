//! `glint bench`: the mesh-size sweep ([`sweep`]), with a progress bar,
//! files in `--out` (CSV and Markdown by [`report`], SVG by [`plot`]) and
//! the Markdown table on stdout.

pub mod builders;
pub mod builders_plot;
pub mod file_mesh;
pub mod measure;
pub mod plot;
pub mod report;
pub mod row;
pub mod sweep;

use std::path::{Path, PathBuf};

use clap::Args;

use glint::progress::Reporter;
use glint::{Error, Result};
use sweep::SweepOptions;

use super::job::set_threads;
use super::report::peak_rss_mb;

/// Options of `glint bench`.
#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    /// Folder for sweep.csv, sweep.md and the plots.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// Largest mesh in triangles (default 4000000; 6000 with --quick).
    #[arg(long, value_name = "N")]
    pub max_triangles: Option<usize>,
    /// A small sweep of seconds: up to 6000 triangles at 64×64, one run
    /// per measurement.
    #[arg(long)]
    pub quick: bool,
    /// Image width (default 1024; 64 with --quick).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height (default 1024; 64 with --quick).
    #[arg(long)]
    pub height: Option<u32>,
    /// Runs of each measurement, of which the median is kept (default 3;
    /// 1 with --quick).
    #[arg(long)]
    pub repeats: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress and no per-mesh lines; the table still goes to stdout.
    #[arg(short, long)]
    pub quiet: bool,
    /// Measure nothing: redraw the plots, sweep.md and the table from the
    /// sweep.csv of an earlier run.
    #[arg(long, value_name = "CSV", conflicts_with_all = ["max_triangles", "quick", "width", "height", "repeats", "threads", "mesh", "builders"])]
    pub from_csv: Option<PathBuf>,
    /// Run the sweep on these glTF meshes instead of the procedural
    /// spheres: each file is decimated below its own triangle count and
    /// instanced above it to reach the sizes; results go to OUT/<file name>/.
    #[arg(long, value_name = "FILE.glb", num_args = 1..)]
    pub mesh: Vec<PathBuf>,
    /// BVH builders to compare on every mesh, comma-separated: binned-sah
    /// (glint's own), obvhs-fastest, obvhs-fast, obvhs-medium, obvhs-slow,
    /// or all.
    #[arg(long, value_name = "LIST", default_value = "all")]
    pub builders: String,
}

/// The sweep's options from the command line.
pub fn options_from(args: &BenchArgs) -> Result<SweepOptions> {
    let mut o = if args.quick {
        SweepOptions::quick()
    } else {
        SweepOptions::full()
    };
    if let Some(n) = args.max_triangles {
        if n == 0 {
            return Err(Error::Invalid("--max-triangles must be at least 1".into()));
        }
        if n > glint::limits::MAX_SCENE_TRIANGLES {
            return Err(Error::Invalid(format!(
                "--max-triangles {n} is over glint's limit of {}",
                glint::limits::MAX_SCENE_TRIANGLES
            )));
        }
        o.max_triangles = n;
    }
    if let Some(w) = args.width {
        o.width = w;
    }
    if let Some(h) = args.height {
        o.height = h;
    }
    if let Some(r) = args.repeats {
        if r == 0 {
            return Err(Error::Invalid("--repeats must be at least 1".into()));
        }
        o.repeats = r;
    }
    glint::RenderSettings {
        width: o.width,
        height: o.height,
        ..glint::RenderSettings::default()
    }
    .validate()?;
    Ok(o)
}

/// `glint bench --from-csv FILE`: the table, sweep.md and plots again.
fn redraw(args: &BenchArgs, csv: &Path) -> Result<()> {
    let bytes = glint::input::read_file(csv, 64 << 20, "CSV file")?;
    let text = String::from_utf8(bytes)
        .map_err(|_| Error::input(csv, None, "", "not a text file (invalid UTF-8)"))?;
    let rows = report::parse_csv(&text, csv)?;
    if rows.is_empty() {
        return Err(Error::input(csv, None, "rows", "the sweep has no rows"));
    }
    let plots = plot::write_plots(&args.out, &rows)?;
    let md = format!(
        "Figures from {} (machine and load as recorded with that run).\n\n{}\n{}",
        csv.display(),
        report::markdown_table(&rows),
        report::scaling_summary(&rows)
    );
    report::write_text(&args.out.join("sweep.md"), &md)?;
    super::out::text(&md)?;
    if !args.quiet {
        super::out::err_line(&format!(
            "glint bench: redrew {} plot(s) in {}",
            plots.len(),
            args.out.display()
        ))?;
    }
    Ok(())
}

/// `glint bench ...`
pub fn run(args: &BenchArgs) -> Result<()> {
    if let Some(csv) = &args.from_csv {
        return redraw(args, csv);
    }
    let options = options_from(args)?;
    let builders = builders::parse_builders(&args.builders).map_err(Error::Invalid)?;
    // Every file is loaded (and refused) before anything is measured.
    let mut sources = Vec::new();
    if args.mesh.is_empty() {
        sources.push((args.out.clone(), sweep::MeshSource::Procedural));
    }
    for path in &args.mesh {
        let mesh = file_mesh::FileMesh::load(path)?;
        sources.push((args.out.join(&mesh.stem), sweep::MeshSource::File(mesh)));
    }
    set_threads(args.threads)?;
    let reporter = Reporter::for_stderr(args.quiet);
    let machine = report::machine();
    for (out, source) in &sources {
        let sizes: Vec<usize> = source
            .meshes(options.max_triangles)
            .iter()
            .map(|m| m.0)
            .collect();
        reporter.say(&format!(
            "glint bench: {} sizes {:?} at {}×{}, {} run(s) each, builders {}, on {machine}",
            match source {
                sweep::MeshSource::Procedural => "procedural spheres,".to_string(),
                sweep::MeshSource::File(f) =>
                    format!("{} ({} triangles),", f.stem, f.triangle_count()),
            },
            {
                let mut s = sizes.clone();
                s.dedup();
                s
            },
            options.width,
            options.height,
            options.repeats,
            builders
                .iter()
                .map(|b| b.name())
                .collect::<Vec<_>>()
                .join(", ")
        ));
        let measured = sweep::run_sweep(&options, source, &builders, &reporter, &|line| {
            reporter.say(line)
        });
        write_outputs(out, &options, &machine, &measured, &reporter)?;
    }
    Ok(())
}

/// Writes a sweep's files into `out` and its tables to stdout.
fn write_outputs(
    out: &Path,
    options: &SweepOptions,
    machine: &str,
    measured: &sweep::SweepResult,
    reporter: &Reporter,
) -> Result<()> {
    let csv = out.join("sweep.csv");
    let text = report::csv(&measured.rows);
    report::write_text(&csv, &text)?;
    // Table and plots from the figures as the CSV holds them (rounded), so
    // that they say exactly what the file says and `--from-csv` redraws
    // the same.
    let rows = report::parse_csv(&text, &csv)?;
    let mut plots = plot::write_plots(out, &rows)?;
    let table = report::markdown_table(&rows);
    let summary = report::scaling_summary(&rows);
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let md = format!(
        "Machine: {machine}\n\nImage {}×{}, 1 spp, Phong, one point light, no shadows; \
         median of {} run(s).\n\nCommand: `{command}`\n\n{table}\n{summary}",
        options.width, options.height, options.repeats
    );
    report::write_text(&out.join("sweep.md"), &md)?;
    super::out::text(&md)?;
    if !measured.builders.is_empty() {
        report::write_text(
            &out.join("builders.csv"),
            &builders::csv(&measured.builders),
        )?;
        let bmd = format!(
            "Machine: {machine}\n\nBVH builders on every mesh of the sweep, {}×{} camera rays \
             and one shadow ray per camera hit toward the light, traced through the single-ray \
             calls (trace only, all threads); median of {} run(s). SAH cost with C_node = C_tri = 1 \
             on the final 8-wide tree.\n\nCommand: `{command}`\n\n{}",
            options.width,
            options.height,
            options.repeats,
            builders::markdown_table(&measured.builders)
        );
        report::write_text(&out.join("builders.md"), &bmd)?;
        super::out::text(&format!("\n{bmd}"))?;
        plots.push(builders_plot::write_builders_plot(out, &measured.builders)?);
    }
    reporter.say(&format!(
        "glint bench: wrote {} and {} plot(s) ({}); peak RSS of the whole sweep {:.0} MiB \
         (VmHWM only grows, so per-mesh memory is the bytes/triangle column)",
        csv.display(),
        plots.len(),
        plots
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", "),
        peak_rss_mb()
    ));
    super::report::check_reporter(reporter)
}
