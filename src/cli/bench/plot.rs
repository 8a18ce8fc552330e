//! SVG plots of the sweep, drawn with plotters' SVG backend: text goes out
//! as SVG `<text>` elements that the viewer sets in its own sans-serif
//! font, so drawing needs no system fonts, fontconfig or freetype.
//!
//! Each figure is against the triangle count, both axes logarithmic:
//! ray tracer in solid lines with dots, rasterizer dashed with squares,
//! the trace-only single-ray rate thin with crosses; smooth meshes in
//! blue, irregular in orange.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use glint::error::{Error, Result};
use glint::settings::Backend;
use glint::workload::MeshKind;

use super::row::{Measured, Row};

/// One figure: what is plotted against the triangle count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Figure {
    /// BVH build (ray tracer) and set-up (rasterizer) time.
    BuildMs,
    /// Samples per second of render time (the ray tracer's camera rays,
    /// the rasterizer's pixel samples), and the ray tracer's trace-only
    /// rate.
    Rate,
    /// Render time after the build.
    RenderMs,
    /// Bytes of acceleration structure and geometry per triangle.
    BytesPerTriangle,
}

impl Figure {
    /// Every figure, in the combined plot's order.
    pub const ALL: [Figure; 4] = [
        Figure::BuildMs,
        Figure::Rate,
        Figure::RenderMs,
        Figure::BytesPerTriangle,
    ];

    /// File name of the figure on its own.
    pub fn file_name(self) -> &'static str {
        match self {
            Figure::BuildMs => "build_ms.svg",
            Figure::Rate => "mrays_per_s.svg",
            Figure::RenderMs => "render_ms.svg",
            Figure::BytesPerTriangle => "bytes_per_triangle.svg",
        }
    }

    fn title(self) -> &'static str {
        match self {
            Figure::BuildMs => "BVH build / raster set-up",
            Figure::Rate => {
                "samples per second (ray tracer: camera rays; rasterizer: pixel samples)"
            }
            Figure::RenderMs => "render time after the build",
            Figure::BytesPerTriangle => "memory per triangle",
        }
    }

    fn y_label(self) -> &'static str {
        match self {
            Figure::BuildMs | Figure::RenderMs => "ms",
            Figure::Rate => "M per s",
            Figure::BytesPerTriangle => "bytes per triangle",
        }
    }
}

/// The plotted quantity of a row, `None` where there is none.
type Value = fn(&Measured, usize) -> Option<f64>;

/// A line of a figure.
struct Series {
    label: String,
    kind: MeshKind,
    backend: Backend,
    style: LineStyle,
    value: Value,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum LineStyle {
    RayTrace,
    Raster,
    TraceOnly,
}

fn series_of(figure: Figure, rows: &[Row]) -> Vec<Series> {
    let mut out = Vec::new();
    for kind in MeshKind::EVERY {
        if !rows.iter().any(|r| r.kind == kind) {
            continue;
        }
        let (rt, ra): (Value, Value) = match figure {
            Figure::BuildMs => (|m, _| Some(m.build_ms), |m, _| Some(m.build_ms)),
            Figure::Rate => (|m, _| Some(m.msamples_per_s), |m, _| Some(m.msamples_per_s)),
            Figure::RenderMs => (|m, _| Some(m.render_ms), |m, _| Some(m.render_ms)),
            Figure::BytesPerTriangle => (
                |m, t| Some(m.bytes_per_triangle(t)),
                |m, t| Some(m.bytes_per_triangle(t)),
            ),
        };
        out.push(Series {
            label: format!("ray tracer, {kind}"),
            kind,
            backend: Backend::RayTrace,
            style: LineStyle::RayTrace,
            value: rt,
        });
        if figure == Figure::Rate {
            out.push(Series {
                label: format!("trace only (Bvh::closest), {kind}"),
                kind,
                backend: Backend::RayTrace,
                style: LineStyle::TraceOnly,
                value: |m, _| m.trace_mrays_per_s,
            });
        }
        out.push(Series {
            label: format!("rasterizer, {kind}"),
            kind,
            backend: Backend::Raster,
            style: LineStyle::Raster,
            value: ra,
        });
    }
    out
}

/// The (triangles, value) points of a series, smallest mesh first;
/// non-positive values (which a log axis cannot show) are left out.
fn points(rows: &[Row], s: &Series) -> Vec<(f64, f64)> {
    let mut p: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.kind == s.kind && r.backend == s.backend)
        .filter_map(|r| {
            let m = r.result.as_ref().ok()?;
            let v = (s.value)(m, r.triangles)?;
            (v > 0.0 && v.is_finite()).then_some((r.triangles as f64, v))
        })
        .collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    p
}

/// A log range around `lo..hi` with some room on both sides.
pub(super) fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let (lo, hi) = if lo < hi {
        (lo, hi)
    } else {
        (lo * 0.5, hi * 2.0)
    };
    lo / 1.5..hi * 1.5
}

fn colour(kind: MeshKind) -> RGBColor {
    match kind {
        MeshKind::Smooth => RGBColor(31, 100, 200),
        MeshKind::Irregular => RGBColor(230, 120, 20),
        MeshKind::File => RGBColor(40, 150, 70),
    }
}

/// Draws `figure` into `area`.
fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    figure: Figure,
    rows: &[Row],
) -> std::result::Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let lines: Vec<(Series, Vec<(f64, f64)>)> = series_of(figure, rows)
        .into_iter()
        .map(|s| {
            let p = points(rows, &s);
            (s, p)
        })
        .collect();
    let all: Vec<(f64, f64)> = lines.iter().flat_map(|(_, p)| p.iter().copied()).collect();
    let mut title = figure.title().to_string();
    if rows
        .iter()
        .any(|r| r.backend == Backend::Raster && r.result.is_err())
    {
        title.push_str(" (rasterizer unavailable)");
    }
    if all.is_empty() {
        area.titled(&format!("{title}: no data"), ("sans-serif", 18))
            .map_err(e)?;
        return Ok(());
    }
    let fold = |f: fn(f64, f64) -> f64, init: f64, pick: fn(&(f64, f64)) -> f64| {
        all.iter().map(pick).fold(init, f)
    };
    let x = padded(
        fold(f64::min, f64::INFINITY, |p| p.0),
        fold(f64::max, 0.0, |p| p.0),
    );
    let y = padded(
        fold(f64::min, f64::INFINITY, |p| p.1),
        fold(f64::max, 0.0, |p| p.1),
    );
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(&title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60);
    if figure == Figure::BytesPerTriangle {
        // Nearly flat: a linear axis from zero reads better.
        let top = fold(f64::max, 0.0, |p| p.1) * 1.25;
        let mut chart = builder
            .build_cartesian_2d(x.log_scale(), 0.0..top)
            .map_err(e)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .x_desc("triangles")
            .y_desc(figure.y_label())
            .x_label_formatter(&|v| format_count(*v))
            .y_label_formatter(&|v| format_value(*v))
            .draw()
            .map_err(e)?;
        draw_lines(&mut chart, &lines, SeriesLabelPosition::LowerRight)
    } else {
        let mut chart = builder
            .build_cartesian_2d(
                x.log_scale(),
                y.clone().log_scale().with_key_points(one_two_five(y)),
            )
            .map_err(e)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .x_desc("triangles")
            .y_desc(figure.y_label())
            .x_label_formatter(&|v| format_count(*v))
            .y_label_formatter(&|v| format_value(*v))
            .draw()
            .map_err(e)?;
        // Rates fall with the mesh size, times grow: keep the legend
        // where the lines are not.
        let at = match figure {
            Figure::Rate => SeriesLabelPosition::LowerLeft,
            _ => SeriesLabelPosition::UpperLeft,
        };
        draw_lines(&mut chart, &lines, at)
    }
}

/// Draws every non-empty line of a figure and its legend.
fn draw_lines<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    lines: &[(Series, Vec<(f64, f64)>)],
    legend: SeriesLabelPosition,
) -> std::result::Result<(), String>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    for (s, p) in lines {
        if p.is_empty() {
            continue;
        }
        let c = colour(s.kind);
        let label = s.label.clone();
        match s.style {
            LineStyle::RayTrace => {
                chart
                    .draw_series(LineSeries::new(p.clone(), c.stroke_width(2)))
                    .map_err(e)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                chart
                    .draw_series(p.iter().map(|&q| Circle::new(q, 3, c.filled())))
                    .map_err(e)?;
            }
            LineStyle::Raster => {
                chart
                    .draw_series(DashedLineSeries::new(p.clone(), 6, 4, c.stroke_width(2)))
                    .map_err(e)?
                    .label(label)
                    .legend(move |(x, y)| {
                        DashedPathElement::new([(x, y), (x + 20, y)], 6, 4, c.stroke_width(2))
                    });
                chart
                    .draw_series(p.iter().map(|&q| {
                        EmptyElement::at(q) + Rectangle::new([(-3, -3), (3, 3)], c.filled())
                    }))
                    .map_err(e)?;
            }
            LineStyle::TraceOnly => {
                chart
                    .draw_series(LineSeries::new(p.clone(), c.stroke_width(1)))
                    .map_err(e)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], c.stroke_width(1))
                    });
                chart
                    .draw_series(p.iter().map(|&q| Cross::new(q, 4, c.stroke_width(1))))
                    .map_err(e)?;
            }
        }
    }
    chart
        .configure_series_labels()
        .position(legend)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()
        .map_err(e)?;
    Ok(())
}

/// Labels for a log axis: the 1, 2, 5 × 10^k values inside `range`, or
/// only the powers of ten when it spans more than 2.5 decades.
pub(super) fn one_two_five(range: std::ops::Range<f64>) -> Vec<f64> {
    let mut out = Vec::new();
    let steps: &[f64] = if range.end / range.start > 10f64.powf(2.5) {
        &[1.0]
    } else {
        &[1.0, 2.0, 5.0]
    };
    let mut decade = 10f64.powf(range.start.log10().floor());
    while decade <= range.end {
        for &m in steps {
            let v = decade * m;
            if range.contains(&v) {
                out.push(v);
            }
        }
        decade *= 10.0;
    }
    out
}

/// 1280 -> "1.3k", 4000000 -> "4M".
pub(super) fn format_count(v: f64) -> String {
    if v >= 1e6 {
        format!("{}M", trim(v / 1e6))
    } else if v >= 1e3 {
        format!("{}k", trim(v / 1e3))
    } else {
        trim(v)
    }
}

pub(super) fn format_value(v: f64) -> String {
    if v >= 1e4 {
        format!("{v:.0e}")
    } else {
        trim(v)
    }
}

fn trim(v: f64) -> String {
    let s = if v >= 10.0 {
        format!("{v:.0}")
    } else if v >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    };
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The SVG text of one figure.
pub fn figure_svg(figure: Figure, rows: &[Row]) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 480)).into_drawing_area();
        draw(&root, figure, rows)
            .and_then(|()| root.present().map_err(|e| e.to_string()))
            .map_err(|e| Error::Invalid(format!("plot {}: {e}", figure.file_name())))?;
    }
    Ok(svg)
}

/// The SVG text of all figures, two by two.
pub fn combined_svg(rows: &[Row]) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1440, 960)).into_drawing_area();
        for (area, figure) in root.split_evenly((2, 2)).iter().zip(Figure::ALL) {
            draw(area, figure, rows).map_err(|e| Error::Invalid(format!("plot sweep.svg: {e}")))?;
        }
        root.present()
            .map_err(|e| Error::Invalid(format!("plot sweep.svg: {e}")))?;
    }
    Ok(svg)
}

/// Writes `sweep.svg` (all figures) and one SVG per [`Figure`] into
/// `dir`; returns the paths written.
pub fn write_plots(dir: &Path, rows: &[Row]) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let path = dir.join("sweep.svg");
    super::report::write_text(&path, &combined_svg(rows)?)?;
    written.push(path);
    for figure in Figure::ALL {
        let path = dir.join(figure.file_name());
        super::report::write_text(&path, &figure_svg(figure, rows)?)?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_two_five_labels() {
        assert_eq!(one_two_five(3.0..60.0), vec![5.0, 10.0, 20.0, 50.0]);
        assert_eq!(one_two_five(0.15..0.6), vec![0.2, 0.5]);
        assert_eq!(
            one_two_five(0.05..4000.0),
            vec![0.1, 1.0, 10.0, 100.0, 1000.0]
        );
    }

    #[test]
    fn axis_labels() {
        assert_eq!(format_count(1280.0), "1.3k");
        assert_eq!(format_count(4e6), "4M");
        assert_eq!(format_count(20480.0), "20k");
        assert_eq!(format_value(0.5), "0.5");
        assert_eq!(format_value(12.0), "12");
    }
}
