//! `builders.svg`: the builder comparison against the triangle count, one
//! line per builder: build time (log–log), the final tree's SAH cost and
//! shadow-ray throughput. One mesh kind is drawn (the file's, else the
//! irregular sphere, whose uneven triangles separate the builders most);
//! the CSV and the table hold every kind.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use glint::error::{Error, Result};
use glint::raytrace::BuildQuality;
use glint::workload::MeshKind;

use super::builders::BuilderRow;
use super::plot::{format_count, format_value, one_two_five, padded};

#[derive(Clone, Copy, PartialEq)]
enum Panel {
    BuildMs,
    Sah,
    ShadowRate,
}

impl Panel {
    const ALL: [Panel; 3] = [Panel::BuildMs, Panel::Sah, Panel::ShadowRate];

    fn title(self) -> &'static str {
        match self {
            Panel::BuildMs => "BVH build time per builder",
            Panel::Sah => "SAH cost of the final 8-wide tree",
            Panel::ShadowRate => "shadow rays per second (any_hit)",
        }
    }

    fn y_label(self) -> &'static str {
        match self {
            Panel::BuildMs => "ms",
            Panel::Sah => "SAH cost",
            Panel::ShadowRate => "Mrays/s",
        }
    }

    fn value(self, r: &BuilderRow) -> f64 {
        match self {
            Panel::BuildMs => r.build_ms,
            Panel::Sah => r.sah,
            Panel::ShadowRate => r.shadow_mrays_per_s,
        }
    }
}

fn colour(b: BuildQuality) -> RGBColor {
    match b {
        BuildQuality::BinnedSah => RGBColor(200, 30, 30),
        BuildQuality::Fastest => RGBColor(120, 120, 120),
        BuildQuality::Fast => RGBColor(31, 100, 200),
        BuildQuality::Medium => RGBColor(40, 150, 70),
        BuildQuality::Slow => RGBColor(150, 60, 170),
    }
}

/// The kind the plot draws.
fn drawn_kind(rows: &[BuilderRow]) -> Option<MeshKind> {
    [MeshKind::File, MeshKind::Irregular, MeshKind::Smooth]
        .into_iter()
        .find(|k| rows.iter().any(|r| r.kind == *k))
}

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: Panel,
    rows: &[BuilderRow],
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let Some(kind) = drawn_kind(rows) else {
        return area
            .titled(&format!("{}: no data", panel.title()), ("sans-serif", 18))
            .map(|_| ())
            .map_err(e);
    };
    let lines: Vec<(BuildQuality, Vec<(f64, f64)>)> = BuildQuality::ALL
        .into_iter()
        .map(|b| {
            let mut p: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.kind == kind && r.builder == b)
                .map(|r| (r.triangles as f64, panel.value(r)))
                .filter(|&(_, v)| v > 0.0 && v.is_finite())
                .collect();
            p.sort_by(|a, b| a.0.total_cmp(&b.0));
            (b, p)
        })
        .filter(|(_, p)| !p.is_empty())
        .collect();
    let all: Vec<(f64, f64)> = lines.iter().flat_map(|(_, p)| p.iter().copied()).collect();
    if all.is_empty() {
        return area
            .titled(&format!("{}: no data", panel.title()), ("sans-serif", 18))
            .map(|_| ())
            .map_err(e);
    }
    let (x0, x1) = all.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.0), b.max(p.0))
    });
    let (y0, y1) = all.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    let title = format!("{} ({kind} mesh)", panel.title());
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60);
    let y = padded(y0, y1);
    let mut chart = builder
        .build_cartesian_2d(
            padded(x0, x1).log_scale(),
            y.clone().log_scale().with_key_points(one_two_five(y)),
        )
        .map_err(e)?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .x_desc("triangles")
        .y_desc(panel.y_label())
        .x_label_formatter(&|v| format_count(*v))
        .y_label_formatter(&|v| format_value(*v))
        .draw()
        .map_err(e)?;
    for (b, p) in &lines {
        let c = colour(*b);
        chart
            .draw_series(LineSeries::new(p.iter().copied(), c.stroke_width(2)))
            .map_err(e)?
            .label(b.name())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(p.iter().map(|&q| Circle::new(q, 3, c.filled())))
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .position(match panel {
            Panel::ShadowRate => SeriesLabelPosition::LowerLeft,
            _ => SeriesLabelPosition::UpperLeft,
        })
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    Ok(())
}

/// Writes `builders.svg` into `dir`; returns its path.
pub fn write_builders_plot(dir: &Path, rows: &[BuilderRow]) -> Result<PathBuf> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1440, 480)).into_drawing_area();
        for (area, panel) in root.split_evenly((1, 3)).iter().zip(Panel::ALL) {
            draw(area, panel, rows)
                .map_err(|e| Error::Invalid(format!("plot builders.svg: {e}")))?;
        }
        root.present()
            .map_err(|e| Error::Invalid(format!("plot builders.svg: {e}")))?;
    }
    let path = dir.join("builders.svg");
    super::report::write_text(&path, &svg)?;
    Ok(path)
}
