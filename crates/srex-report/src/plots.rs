//! PNG figures drawn with plotters (pure Rust: bitmap backend, text rendered by `ab_glyph`
//! with the embedded DejaVu Sans font of the `dejavu` crate; no system font library).
//!
//! Per run, like the paper's Figs. 4–13 ([`run_figures`]): the Cartesian path (in the task's
//! plane and a 3-D view, desired red / measured blue as in the paper), Cartesian errors X/Y/Z,
//! joint tracking (7 panels), joint errors, control inputs, and the controller's reaching
//! factor `Q` and TDE estimate `ĥ` ([`RUN_FIGURES_EXTRA`]). Helpers for other figures:
//! [`time_plot`] (several lines over time), [`scatter_plot`] / [`scatter_groups`] (labelled
//! points, e.g. the STSMC Pareto front with MSTFLTDC and TDC marked), [`torque_overlay`]
//! (two controllers' torques on the same axes) and [`robustness_figure`] (a metric against a
//! swept parameter, one line per controller).
//!
//! Drawing rules: lines are 1 px (thick joins draw spikes past the axes), and a signal with
//! more samples than the panel has pixel columns is drawn as its min–max envelope per column
//! ([`minmax_decimate`]), so chattering shows as a band of the right height and nothing is
//! aliased away. Desired signals are drawn dashed on top of the measured ones. Every value
//! axis spans at least a stated minimum around its data's mid-point ([`MIN_SPAN_ANGLE_DEG`],
//! …), so a joint that barely moves is not blown up to fill the panel. Legends sit inside the
//! plotting area with a translucent background; point labels near the right edge are drawn
//! to the left of their point.
//!
//! Units on the axes: joint angles in degrees, Cartesian positions in m, Cartesian errors in
//! mm, torques in N·m, time in s.

use srex_sim::Recording;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
use std::sync::Once;

/// A figure could not be drawn or written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotError(pub String);

impl std::fmt::Display for PlotError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "plot error: {}", self.0)
    }
}
impl std::error::Error for PlotError {}

fn err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError(e.to_string())
}

/// Desired / reference colour (paper: red).
pub const DESIRED: RGBColor = RGBColor(214, 39, 40);
/// Measured / actual colour (paper: blue).
pub const MEASURED: RGBColor = RGBColor(31, 119, 180);
/// Line colours for generic plots, in order.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

const FONT: &str = "sans-serif";

fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Minimum span of a joint-angle axis, deg (±1° around the mid-point).
pub const MIN_SPAN_ANGLE_DEG: f64 = 2.0;
/// Minimum span of a joint-error axis, deg (±0.005°, ten times the default run's error floor).
pub const MIN_SPAN_ERROR_DEG: f64 = 0.01;
/// Minimum span of a torque axis, N·m (±0.5 N·m).
pub const MIN_SPAN_TORQUE_NM: f64 = 1.0;
/// Minimum span of a Cartesian-error axis, mm (±0.05 mm).
pub const MIN_SPAN_CARTESIAN_ERROR_MM: f64 = 0.1;
/// Minimum span of a Cartesian-position axis, m (±2.5 cm).
pub const MIN_SPAN_POSITION_M: f64 = 0.05;

/// One line of a panel: label, x values, y values, colour, dashed (desired signals).
struct Line<'a> {
    label: String,
    x: &'a [f64],
    y: Vec<f64>,
    color: RGBColor,
    dashed: bool,
}

fn range<'a>(lines: &'a [Line<'a>], f: impl Fn(&'a Line<'a>) -> &'a [f64], min_span: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for l in lines {
        for &v in f(l) {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    span_range(lo, hi, min_span)
}

/// `[lo, hi]` padded by 6 % and widened to at least `min_span` around its mid-point.
fn span_range(lo: f64, hi: f64, min_span: f64) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    let mid = 0.5 * (lo + hi);
    let span = ((hi - lo) * 1.12).max(min_span).max(1e-12 * mid.abs()).max(1e-12);
    (mid - 0.5 * span, mid + 0.5 * span)
}

/// Min–max decimation of `(x, y)` to about `columns` buckets of equal sample count: each
/// bucket contributes its minimum and its maximum (in time order), so the 1-px polyline through
/// them covers the signal's full excursion in every pixel column. Non-finite samples are
/// dropped. Inputs with at most `2 · columns` samples are returned unchanged.
pub fn minmax_decimate(x: &[f64], y: &[f64], columns: usize) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
    if columns == 0 || pts.len() <= 2 * columns {
        return pts;
    }
    let per = pts.len().div_ceil(columns);
    let mut out = Vec::with_capacity(2 * columns + 2);
    for b in pts.chunks(per) {
        let (mut imin, mut imax) = (0, 0);
        for (j, p) in b.iter().enumerate() {
            if p.1 < b[imin].1 {
                imin = j;
            }
            if p.1 > b[imax].1 {
                imax = j;
            }
        }
        let (a, c) = if imin <= imax { (imin, imax) } else { (imax, imin) };
        out.push(b[a]);
        if c != a {
            out.push(b[c]);
        }
    }
    out
}

#[allow(clippy::too_many_arguments)]
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    x_label: &str,
    y_label: &str,
    lines: &[Line<'_>],
    legend: bool,
    min_span: f64,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let (x0, x1) = {
        let (lo, hi) = (lines.iter().flat_map(|l| l.x.first()).fold(f64::INFINITY, |a, &b| a.min(b)), lines.iter().flat_map(|l| l.x.last()).fold(f64::NEG_INFINITY, |a, &b| a.max(b)));
        if lo.is_finite() && hi > lo { (lo, hi) } else { range(lines, |l| l.x, 0.0) }
    };
    let (y0, y1) = range(lines, |l| &l.y, min_span);
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 22))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .light_line_style(RGBColor(235, 235, 235))
        .y_label_formatter(&|v| fmt_tick(*v))
        .x_label_formatter(&|v| fmt_tick(*v))
        .draw()
        .map_err(err)?;
    let columns = chart.plotting_area().dim_in_pixel().0 as usize;
    // Measured (solid) first, desired (dashed) on top.
    let mut order: Vec<&Line<'_>> = lines.iter().collect();
    order.sort_by_key(|l| l.dashed);
    for l in order {
        let c = l.color;
        let pts = minmax_decimate(l.x, &l.y, columns);
        let dashed = l.dashed;
        let s = if dashed {
            chart.draw_series(DashedLineSeries::new(pts, 10, 6, c.stroke_width(2))).map_err(err)?
        } else {
            chart.draw_series(LineSeries::new(pts, c.stroke_width(1))).map_err(err)?
        };
        if legend {
            s.label(l.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(if dashed { 2 } else { 3 })));
        }
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .label_font((FONT, 15))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

fn fmt_tick(v: f64) -> String {
    let a = v.abs();
    if a < 1e-10 {
        "0".into()
    } else if (v - v.round()).abs() < 1e-9 * a.max(1.0) && a < 1e5 {
        format!("{v:.0}")
    } else if !(1e-3..1e4).contains(&a) {
        format!("{v:.1e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.3}")
    }
}

fn title_area<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, title: &str) -> Result<DrawingArea<DB, Shift>, PlotError>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    root.titled(title, (FONT, 30).into_font().style(FontStyle::Bold)).map_err(err)
}

/// Several lines over time in one panel. `lines`: `(label, y)` with `y.len() == t.len()`.
/// Writes a 1400 × 800 PNG to `path`.
pub fn time_plot(path: &Path, title: &str, y_label: &str, t: &[f64], lines: &[(&str, &[f64])]) -> Result<(), PlotError> {
    register_fonts();
    let root = BitMapBackend::new(path, (1400, 800)).into_drawing_area();
    let area = title_area(&root, title)?;
    let ls: Vec<Line<'_>> =
        lines.iter().enumerate().map(|(j, (l, y))| Line { label: l.to_string(), x: t, y: y.to_vec(), color: PALETTE[j % PALETTE.len()], dashed: false }).collect();
    draw_panel(&area, "", "time (s)", y_label, &ls, true, 0.0)?;
    root.present().map_err(err)
}

/// A point of [`scatter_plot`].
#[derive(Clone, Debug, PartialEq)]
pub struct ScatterPoint {
    /// x value.
    pub x: f64,
    /// y value.
    pub y: f64,
    /// Text drawn next to the point (may be empty).
    pub label: String,
}

/// How a [`ScatterGroup`]'s points are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// Small filled circle (many points, e.g. a sweep).
    Dot,
    /// Large ring with a cross and a bold label (one highlighted point).
    Star,
    /// Large filled diamond-ish square with a bold label (a second highlighted point).
    Square,
    /// Hollow circle (e.g. unstable points).
    Ring,
}

/// A set of points of [`scatter_groups`] with one legend entry.
#[derive(Clone, Debug, PartialEq)]
pub struct ScatterGroup {
    /// Legend text.
    pub legend: String,
    /// The points.
    pub points: Vec<ScatterPoint>,
    /// Colour.
    pub color: RGBColor,
    /// Marker.
    pub marker: Marker,
}

/// Scatter plot of labelled points (blue) with an optional highlighted point (red star, bold
/// label), e.g. RMS error vs chattering index of an STSMC gain sweep with MSTFLTDC marked;
/// `points_legend` names the points in the legend. [`scatter_groups`] with two groups.
#[allow(clippy::too_many_arguments)]
pub fn scatter_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[ScatterPoint],
    highlight: Option<&ScatterPoint>,
    log_x: bool,
    log_y: bool,
) -> Result<(), PlotError> {
    let mut groups = vec![ScatterGroup { legend: "points".into(), points: points.to_vec(), color: MEASURED, marker: Marker::Dot }];
    if let Some(h) = highlight {
        groups.push(ScatterGroup { legend: h.label.clone(), points: vec![h.clone()], color: DESIRED, marker: Marker::Star });
    }
    scatter_groups(path, title, x_label, y_label, &groups, log_x, log_y)
}

/// Scatter plot of several groups of labelled points, one legend entry per group (groups with
/// no drawable point are left out of the legend). `log_x`/`log_y` use logarithmic axes
/// (non-positive values are then skipped). A point label is drawn right of its point, or left
/// of it in the right quarter of the plot, so it stays inside the canvas.
/// Writes a 1400 × 1000 PNG to `path`.
pub fn scatter_groups(path: &Path, title: &str, x_label: &str, y_label: &str, groups: &[ScatterGroup], log_x: bool, log_y: bool) -> Result<(), PlotError> {
    register_fonts();
    let log_x = log_x && log_axis_ok(groups.iter().flat_map(|g| g.points.iter().map(|p| p.x)));
    let log_y = log_y && log_axis_ok(groups.iter().flat_map(|g| g.points.iter().map(|p| p.y)));
    let root = BitMapBackend::new(path, (1400, 1000)).into_drawing_area();
    let area = title_area(&root, title)?;
    let ok = |p: &&ScatterPoint| p.x.is_finite() && p.y.is_finite() && (!log_x || p.x > 0.0) && (!log_y || p.y > 0.0);
    let all: Vec<&ScatterPoint> = groups.iter().flat_map(|g| g.points.iter()).filter(ok).collect();
    let bounds = |f: fn(&ScatterPoint) -> f64, log: bool, right_pad: f64| {
        let lo = all.iter().map(|p| f(p)).fold(f64::INFINITY, f64::min);
        let hi = all.iter().map(|p| f(p)).fold(f64::NEG_INFINITY, f64::max);
        if !lo.is_finite() {
            return if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            let (l, h) = (lo.ln(), hi.ln());
            let pad = ((h - l) * 0.08).max(0.1);
            ((l - pad).exp(), (h + pad * right_pad).exp())
        } else {
            let pad = ((hi - lo) * 0.08).max(1e-9 + 0.05 * lo.abs());
            (lo - pad, hi + pad * right_pad)
        }
    };
    let (x0, x1) = bounds(|p| p.x, log_x, 1.0);
    // extra room at the top for the legend
    let (y0, y1) = bounds(|p| p.y, log_y, 3.0);
    let frac = |v: f64, a: f64, b: f64, log: bool| if log { (v.ln() - a.ln()) / (b.ln() - a.ln()) } else { (v - a) / (b - a) };
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .label_style((FONT, 16))
                .axis_desc_style((FONT, 19))
                .light_line_style(RGBColor(235, 235, 235))
                .x_label_formatter(&|v| fmt_tick(*v))
                .y_label_formatter(&|v| fmt_tick(*v))
                .draw()
                .map_err(err)?;
            for g in groups {
                let pts: Vec<&ScatterPoint> = g.points.iter().filter(ok).collect();
                if pts.is_empty() {
                    continue;
                }
                let (c, m) = (g.color, g.marker);
                let bold = matches!(m, Marker::Star | Marker::Square);
                for p in &pts {
                    let left = frac(p.x, x0, x1, log_x) > 0.75;
                    let size = if bold { 19 } else { 14 };
                    let font = (FONT, size).into_font().style(if bold { FontStyle::Bold } else { FontStyle::Normal }).color(&if bold { c } else { RGBColor(50, 50, 50) });
                    let font = if left { font.pos(Pos::new(HPos::Right, VPos::Bottom)) } else { font.pos(Pos::new(HPos::Left, VPos::Bottom)) };
                    let off = if bold { 14 } else { 8 };
                    let text = Text::new(p.label.clone(), (if left { -off } else { off }, -off / 2), font);
                    let at = EmptyElement::at((p.x, p.y));
                    let pa = chart.plotting_area();
                    match m {
                        Marker::Dot => pa.draw(&(at + Circle::new((0, 0), 6, c.filled()) + text)),
                        Marker::Ring => pa.draw(&(at + Circle::new((0, 0), 7, c.stroke_width(2)) + text)),
                        Marker::Star => pa.draw(&(at + Cross::new((0, 0), 12, c.stroke_width(4)) + Circle::new((0, 0), 12, c.stroke_width(3)) + text)),
                        Marker::Square => pa.draw(&(at + Rectangle::new([(-10, -10), (10, 10)], c.filled()) + text)),
                    }
                    .map_err(err)?;
                }
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(err)?
                    .label(g.legend.clone())
                    .legend(move |(x, y)| match m {
                        Marker::Dot => Circle::new((x + 10, y), 6, c.filled()).into_dyn(),
                        Marker::Ring => Circle::new((x + 10, y), 7, c.stroke_width(2)).into_dyn(),
                        Marker::Star => Circle::new((x + 10, y), 8, c.stroke_width(3)).into_dyn(),
                        Marker::Square => Rectangle::new([(x + 3, y - 7), (x + 17, y + 7)], c.filled()).into_dyn(),
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK.mix(0.5))
                .label_font((FONT, 17))
                .draw()
                .map_err(err)?;
        }};
    }
    match (log_x, log_y) {
        (false, false) => body!(ChartBuilder::on(&area).margin(20).margin_right(40).x_label_area_size(60).y_label_area_size(100).build_cartesian_2d(x0..x1, y0..y1).map_err(err)?),
        (true, false) => body!(ChartBuilder::on(&area).margin(20).margin_right(40).x_label_area_size(60).y_label_area_size(100).build_cartesian_2d((x0..x1).log_scale(), y0..y1).map_err(err)?),
        (false, true) => body!(ChartBuilder::on(&area).margin(20).margin_right(40).x_label_area_size(60).y_label_area_size(100).build_cartesian_2d(x0..x1, (y0..y1).log_scale()).map_err(err)?),
        (true, true) => body!(ChartBuilder::on(&area).margin(20).margin_right(40).x_label_area_size(60).y_label_area_size(100).build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(err)?),
    }
    root.present().map_err(err)
}

/// A metric against a swept parameter, one line with markers per controller, e.g. joint RMS
/// error or worst-joint chattering against the transport delay (0–3 samples) or the encoder
/// resolution. `series`: `(controller, y)` with `y.len() == x.len()`; NaN (or, on a log axis,
/// non-positive) points are skipped and break the line. [`robustness_figure_marked`] also
/// marks unstable points. Writes a 1400 × 900 PNG to `path`.
#[allow(clippy::too_many_arguments)]
pub fn robustness_figure(path: &Path, title: &str, x_label: &str, y_label: &str, x: &[f64], series: &[(&str, Vec<f64>)], log_x: bool, log_y: bool) -> Result<(), PlotError> {
    robustness_figure_marked(path, title, x_label, y_label, x, series, &[], log_x, log_y)
}

/// Whether a logarithmic axis over `vals` would show labelled ticks: every finite value
/// positive and the range at least one decade (plotters labels only the powers of ten on a
/// log axis, so a narrower range would show no tick label at all; such axes fall back to linear).
fn log_axis_ok(vals: impl Iterator<Item = f64>) -> bool {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        if v <= 0.0 {
            return false;
        }
        lo = lo.min(v);
        hi = hi.max(v);
    }
    lo.is_finite() && hi / lo >= 10.0
}

/// [`robustness_figure`] with `unstable[j][k] == true` drawing point `k` of series `j` as a
/// large hollow ring with a cross ("unstable" in the legend); `unstable` may be shorter than
/// `series` (missing entries = stable).
#[allow(clippy::too_many_arguments)]
pub fn robustness_figure_marked(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    x: &[f64],
    series: &[(&str, Vec<f64>)],
    unstable: &[Vec<bool>],
    log_x: bool,
    log_y: bool,
) -> Result<(), PlotError> {
    register_fonts();
    let log_x = log_x && log_axis_ok(x.iter().copied());
    let log_y = log_y && log_axis_ok(series.iter().flat_map(|(_, y)| y.iter().copied()));
    let root = BitMapBackend::new(path, (1400, 900)).into_drawing_area();
    let area = title_area(&root, title)?;
    let okx = |v: f64| v.is_finite() && (!log_x || v > 0.0);
    let oky = |v: f64| v.is_finite() && (!log_y || v > 0.0);
    let pts: Vec<(f64, f64)> = series.iter().flat_map(|(_, y)| x.iter().copied().zip(y.iter().copied())).filter(|p| okx(p.0) && oky(p.1)).collect();
    let lim = |vals: Vec<f64>, log: bool, top: f64| -> (f64, f64) {
        let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !lo.is_finite() {
            return if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            let (l, h) = (lo.ln(), hi.ln());
            let pad = ((h - l) * 0.08).max(0.1);
            ((l - pad).exp(), (h + top * pad).exp())
        } else {
            let pad = ((hi - lo) * 0.08).max(1e-12 + 0.05 * lo.abs().max(hi.abs()));
            (lo - pad, hi + top * pad)
        }
    };
    let (x0, x1) = lim(pts.iter().map(|p| p.0).collect(), log_x, 1.0);
    let (y0, y1) = lim(pts.iter().map(|p| p.1).collect(), log_y, 4.0);
    macro_rules! body {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .label_style((FONT, 16))
                .axis_desc_style((FONT, 19))
                .light_line_style(RGBColor(235, 235, 235))
                .x_label_formatter(&|v| fmt_tick(*v))
                .y_label_formatter(&|v| fmt_tick(*v))
                .draw()
                .map_err(err)?;
            let mut any_unstable = false;
            for (j, (name, y)) in series.iter().enumerate() {
                let c = PALETTE[j % PALETTE.len()];
                // one polyline per run of drawable points
                let mut run: Vec<(f64, f64)> = Vec::new();
                let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
                for (&xv, &yv) in x.iter().zip(y) {
                    if okx(xv) && oky(yv) {
                        run.push((xv, yv));
                    } else if !run.is_empty() {
                        runs.push(std::mem::take(&mut run));
                    }
                }
                if !run.is_empty() {
                    runs.push(run);
                }
                for r in &runs {
                    chart.draw_series(LineSeries::new(r.iter().copied(), c.stroke_width(2))).map_err(err)?;
                }
                let drawable: Vec<(f64, f64)> = runs.concat();
                chart
                    .draw_series(drawable.iter().map(|&p| Circle::new(p, 6, c.filled())))
                    .map_err(err)?
                    .label(name.to_string())
                    .legend(move |(x, y)| EmptyElement::at((x, y)) + PathElement::new(vec![(0, 0), (24, 0)], c.stroke_width(2)) + Circle::new((12, 0), 5, c.filled()));
                let flags = unstable.get(j);
                let bad: Vec<(f64, f64)> = x.iter().zip(y).enumerate().filter(|(k, (xv, yv))| flags.and_then(|f| f.get(*k)).copied().unwrap_or(false) && okx(**xv) && oky(**yv)).map(|(_, (xv, yv))| (*xv, *yv)).collect();
                any_unstable |= !bad.is_empty();
                chart.draw_series(bad.iter().map(|&p| EmptyElement::at(p) + Circle::new((0, 0), 12, BLACK.stroke_width(2)) + Cross::new((0, 0), 8, BLACK.stroke_width(2)))).map_err(err)?;
            }
            if any_unstable {
                chart
                    .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                    .map_err(err)?
                    .label("unstable")
                    .legend(|(x, y)| EmptyElement::at((x + 12, y)) + Circle::new((0, 0), 9, BLACK.stroke_width(2)) + Cross::new((0, 0), 6, BLACK.stroke_width(2)));
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK.mix(0.5))
                .label_font((FONT, 17))
                .draw()
                .map_err(err)?;
        }};
    }
    match (log_x, log_y) {
        (false, false) => body!(ChartBuilder::on(&area).margin(20).margin_right(40).x_label_area_size(60).y_label_area_size(100).build_cartesian_2d(x0..x1, y0..y1).map_err(err)?),
        (true, false) => body!(ChartBuilder::on(&area).margin(20).margin_right(40).x_label_area_size(60).y_label_area_size(100).build_cartesian_2d((x0..x1).log_scale(), y0..y1).map_err(err)?),
        (false, true) => body!(ChartBuilder::on(&area).margin(20).margin_right(40).x_label_area_size(60).y_label_area_size(100).build_cartesian_2d(x0..x1, (y0..y1).log_scale()).map_err(err)?),
        (true, true) => body!(ChartBuilder::on(&area).margin(20).margin_right(40).x_label_area_size(60).y_label_area_size(100).build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(err)?),
    }
    root.present().map_err(err)
}

/// A series of [`joint_grid`]: label, colour, dashed, values per sample and channel.
type GridSeries<'a, const N: usize> = (&'a str, RGBColor, bool, Vec<[f64; N]>);

/// A grid of panels over time, one per channel `i`, each with the given lines; every value
/// axis spans at least `min_span`.
fn joint_grid<const N: usize>(path: &Path, title: &str, y_label: &str, t: &[f64], series: &[GridSeries<'_, N>], min_span: f64) -> Result<(), PlotError> {
    let cols = 2;
    let rows = N.div_ceil(cols).max(1);
    let root = BitMapBackend::new(path, (1600, 360 * rows as u32 + 60)).into_drawing_area();
    let area = title_area(&root, title)?;
    let cells = area.split_evenly((rows, cols));
    for (i, cell) in cells.iter().enumerate().take(N) {
        let lines: Vec<Line<'_>> =
            series.iter().map(|(l, c, d, v)| Line { label: l.to_string(), x: t, y: v.iter().map(|x| x[i]).collect(), color: *c, dashed: *d }).collect();
        draw_panel(cell, &format!("joint {}", i + 1), "time (s)", y_label, &lines, i == 0, min_span)?;
    }
    root.present().map_err(err)
}

fn to_deg<const N: usize>(v: &[nalgebra::SVector<f64, N>]) -> Vec<[f64; N]> {
    v.iter().map(|x| std::array::from_fn(|i| x[i].to_degrees())).collect()
}

fn to_arr<const N: usize>(v: &[nalgebra::SVector<f64, N>]) -> Vec<[f64; N]> {
    v.iter().map(|x| std::array::from_fn(|i| x[i])).collect()
}

/// Joint tracking, one panel per joint: measured `q` (blue, solid) under desired `q_d` (red,
/// dashed), deg; each axis spans at least [`MIN_SPAN_ANGLE_DEG`].
pub fn joint_tracking<const N: usize>(rec: &Recording<N>, path: &Path, title: &str) -> Result<(), PlotError> {
    register_fonts();
    joint_grid(path, title, "angle (deg)", &rec.t, &[("measured q", MEASURED, false, to_deg(&rec.q)), ("desired q_d", DESIRED, true, to_deg(&rec.q_d))], MIN_SPAN_ANGLE_DEG)
}

/// Joint tracking errors `e = q − q_d`, one panel per joint, deg (axes at least [`MIN_SPAN_ERROR_DEG`]).
pub fn joint_errors<const N: usize>(rec: &Recording<N>, path: &Path, title: &str) -> Result<(), PlotError> {
    register_fonts();
    joint_grid(path, title, "error (deg)", &rec.t, &[("e = q - q_d", MEASURED, false, to_deg(&rec.joint_error()))], MIN_SPAN_ERROR_DEG)
}

/// Control inputs `τ`, one panel per joint, N·m (axes at least [`MIN_SPAN_TORQUE_NM`]).
pub fn torques<const N: usize>(rec: &Recording<N>, path: &Path, title: &str) -> Result<(), PlotError> {
    register_fonts();
    joint_grid(path, title, "torque (N·m)", &rec.t, &[("commanded tau", MEASURED, false, to_arr(&rec.tau))], MIN_SPAN_TORQUE_NM)
}

/// The controller's reaching factor `Q` (term `reaching`, dimensionless, 1 on the surface) and
/// its TDE estimate `ĥ` (term `h_hat`, rad/s²: the acceleration the nominal does not explain, eq. 17), one row per joint: `Q` left, `ĥ` right. A
/// recording without these terms draws empty panels.
pub fn reaching_and_tde<const N: usize>(rec: &Recording<N>, path: &Path, title: &str) -> Result<(), PlotError> {
    register_fonts();
    let term = |name: &str| -> Vec<nalgebra::SVector<f64, N>> {
        match rec.term_names().iter().position(|n| n == name) {
            Some(j) => (0..rec.len()).map(|k| *rec.term(k, j)).collect(),
            None => vec![nalgebra::SVector::repeat(f64::NAN); rec.len()],
        }
    };
    let (q, h) = (term("reaching"), term("h_hat"));
    let root = BitMapBackend::new(path, (1600, 300 * N as u32 + 60)).into_drawing_area();
    let area = title_area(&root, title)?;
    let cells = area.split_evenly((N.max(1), 2));
    for i in 0..N {
        let lq = [Line { label: "Q".into(), x: &rec.t, y: q.iter().map(|v| v[i]).collect(), color: PALETTE[2], dashed: false }];
        draw_panel(&cells[2 * i], &format!("joint {}: reaching factor Q", i + 1), "time (s)", "Q (-)", &lq, false, 0.1)?;
        let lh = [Line { label: "h_hat".into(), x: &rec.t, y: h.iter().map(|v| v[i]).collect(), color: PALETTE[4], dashed: false }];
        draw_panel(&cells[2 * i + 1], &format!("joint {}: TDE estimate ĥ", i + 1), "time (s)", "ĥ (rad/s²)", &lh, false, MIN_SPAN_TORQUE_NM)?;
    }
    root.present().map_err(err)
}

/// Several runs' torques on the same axes, one panel per joint in `joints` (0-based), e.g.
/// MSTFLTDC against STSMC (paper Figs. 8 and 13). `runs`: `(label, recording)`, drawn in
/// order with [`PALETTE`] colours, the first one on top; `t_window` restricts the time axis
/// (s). Writes a 1600 × (300 · panels + 60) PNG.
pub fn torque_overlay<const N: usize>(path: &Path, title: &str, runs: &[(&str, &Recording<N>)], joints: &[usize], t_window: Option<(f64, f64)>) -> Result<(), PlotError> {
    register_fonts();
    let joints: Vec<usize> = joints.iter().copied().filter(|&j| j < N).collect();
    let root = BitMapBackend::new(path, (1600, 300 * joints.len().max(1) as u32 + 60)).into_drawing_area();
    let area = title_area(&root, title)?;
    let cells = area.split_evenly((joints.len().max(1), 1));
    let (ta, tb) = t_window.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let windows: Vec<(usize, usize)> = runs.iter().map(|(_, r)| (r.t.partition_point(|&t| t < ta), r.t.partition_point(|&t| t <= tb))).collect();
    for (cell, &j) in cells.iter().zip(&joints) {
        let mut lines: Vec<Line<'_>> = runs
            .iter()
            .zip(&windows)
            .enumerate()
            .map(|(k, ((l, r), &(a, b)))| Line { label: l.to_string(), x: &r.t[a..b], y: r.tau[a..b].iter().map(|v| v[j]).collect(), color: PALETTE[k % PALETTE.len()], dashed: false })
            .collect();
        lines.reverse(); // the first run drawn last, on top
        draw_panel(cell, &format!("joint {}", j + 1), "time (s)", "torque (N·m)", &lines, true, MIN_SPAN_TORQUE_NM)?;
    }
    root.present().map_err(err)
}

/// Cartesian errors `x − x_d` along X, Y, Z (base frame) over time, mm (axes at least
/// [`MIN_SPAN_CARTESIAN_ERROR_MM`]).
pub fn cartesian_errors<const N: usize>(rec: &Recording<N>, path: &Path, title: &str) -> Result<(), PlotError> {
    register_fonts();
    let root = BitMapBackend::new(path, (1400, 1100)).into_drawing_area();
    let area = title_area(&root, title)?;
    let e = rec.cartesian_error();
    for (a, cell) in area.split_evenly((3, 1)).iter().enumerate() {
        let name = ["X", "Y", "Z"][a];
        let y = e.iter().map(|v| v[a] * 1e3).collect();
        draw_panel(cell, &format!("{name} error"), "time (s)", &format!("e_{name} (mm)"), &[Line { label: format!("e_{name}"), x: &rec.t, y, color: MEASURED, dashed: false }], false, MIN_SPAN_CARTESIAN_ERROR_MM)?;
    }
    root.present().map_err(err)
}

/// The base-frame axes `(a, b)` of the coordinate plane closest to the best-fit plane of
/// `points` (the plane whose normal is the base axis best aligned with the points'
/// least-variance direction): the SREx default triangle lies in the Y–Z plane, giving `(1, 2)`.
pub fn task_plane_axes(points: &[nalgebra::Vector3<f64>]) -> (usize, usize) {
    let finite: Vec<&nalgebra::Vector3<f64>> = points.iter().filter(|p| p.iter().all(|v| v.is_finite())).collect();
    if finite.len() < 3 {
        return (1, 2);
    }
    let mean = finite.iter().fold(nalgebra::Vector3::zeros(), |a, p| a + *p) / finite.len() as f64;
    let cov = finite.iter().fold(nalgebra::Matrix3::zeros(), |a, p| a + (*p - mean) * (*p - mean).transpose());
    let eig = nalgebra::SymmetricEigen::new(cov);
    let k = eig.eigenvalues.imin();
    let normal = eig.eigenvectors.column(k);
    match normal.iamax() {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// The tool path, desired (red, dashed) over measured (blue), m: left, in the task's plane
/// ([`task_plane_axes`]: Y–Z for the SREx triangle) with equal scales; right, a 3-D view.
pub fn cartesian_path<const N: usize>(rec: &Recording<N>, path: &Path, title: &str) -> Result<(), PlotError> {
    register_fonts();
    let root = BitMapBackend::new(path, (1800, 860)).into_drawing_area();
    let area = title_area(&root, title)?;
    let (a, b) = task_plane_axes(&rec.x_d);
    let names = ["X (m)", "Y (m)", "Z (m)"];
    let cells = area.split_evenly((1, 2));
    let xd: Vec<f64> = rec.x_d.iter().map(|v| v[a]).collect();
    let xm: Vec<f64> = rec.x.iter().map(|v| v[a]).collect();
    let lines = [
        Line { label: "measured".into(), x: &xm, y: rec.x.iter().map(|v| v[b]).collect(), color: MEASURED, dashed: false },
        Line { label: "desired".into(), x: &xd, y: rec.x_d.iter().map(|v| v[b]).collect(), color: DESIRED, dashed: true },
    ];
    // Equal scales on both axes so the triangle keeps its shape; the desired path sets the
    // window (a diverging measured path is clipped at 3× its size).
    let (dx0, dx1) = range(&lines[1..], |l| l.x, MIN_SPAN_POSITION_M);
    let (dy0, dy1) = range(&lines[1..], |l| &l.y, MIN_SPAN_POSITION_M);
    let (mx0, mx1) = range(&lines, |l| l.x, MIN_SPAN_POSITION_M);
    let (my0, my1) = range(&lines, |l| &l.y, MIN_SPAN_POSITION_M);
    let dhalf = 0.5 * (dx1 - dx0).max(dy1 - dy0);
    let half = (0.5 * (mx1 - mx0).max(my1 - my0)).min(3.0 * dhalf);
    let (cx, cy) = (0.5 * (dx0 + dx1), 0.5 * (dy0 + dy1));
    {
        let mut chart = ChartBuilder::on(&cells[0])
            .caption(format!("in the task plane ({} vs {})", &names[b][..1], &names[a][..1]), (FONT, 22))
            .margin(14)
            .x_label_area_size(46)
            .y_label_area_size(80)
            .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(names[a])
            .y_desc(names[b])
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .light_line_style(RGBColor(235, 235, 235))
            .x_label_formatter(&|v| fmt_tick(*v))
            .y_label_formatter(&|v| fmt_tick(*v))
            .draw()
            .map_err(err)?;
        for l in &lines {
            let c = l.color;
            let pts = l.x.iter().copied().zip(l.y.iter().copied()).filter(|p| p.0.is_finite() && p.1.is_finite());
            let s = if l.dashed {
                chart.draw_series(DashedLineSeries::new(pts.collect::<Vec<_>>(), 10, 6, c.stroke_width(2))).map_err(err)?
            } else {
                chart.draw_series(LineSeries::new(pts, c.stroke_width(2))).map_err(err)?
            };
            s.label(l.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .label_font((FONT, 15))
            .draw()
            .map_err(err)?;
    }
    // 3-D view, the same cube around the desired path's centre.
    let c3 = {
        let fin: Vec<&nalgebra::Vector3<f64>> = rec.x_d.iter().filter(|p| p.iter().all(|v| v.is_finite())).collect();
        let lo = fin.iter().fold(nalgebra::Vector3::repeat(f64::INFINITY), |m, p| m.inf(p));
        let hi = fin.iter().fold(nalgebra::Vector3::repeat(f64::NEG_INFINITY), |m, p| m.sup(p));
        if fin.is_empty() { nalgebra::Vector3::zeros() } else { 0.5 * (lo + hi) }
    };
    let h3 = half;
    let mut chart = ChartBuilder::on(&cells[1])
        .caption("3-D view (base frame)", (FONT, 22))
        .margin(20)
        .build_cartesian_3d(c3.x - h3..c3.x + h3, c3.z - h3..c3.z + h3, c3.y - h3..c3.y + h3)
        .map_err(err)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.9;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart
        .configure_axes()
        .light_grid_style(RGBColor(230, 230, 230))
        .label_style((FONT, 13))
        .max_light_lines(3)
        .x_formatter(&|v| format!("X {}", fmt_tick(*v)))
        .y_formatter(&|v| format!("Z {}", fmt_tick(*v)))
        .z_formatter(&|v| format!("Y {}", fmt_tick(*v)))
        .draw()
        .map_err(err)?;
    let inside = |p: &nalgebra::Vector3<f64>| p.iter().all(|v| v.is_finite()) && (p - c3).amax() <= h3;
    chart.draw_series(LineSeries::new(rec.x.iter().filter(|p| inside(p)).map(|p| (p.x, p.z, p.y)), MEASURED.stroke_width(2))).map_err(err)?.label("measured").legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], MEASURED.stroke_width(3)));
    chart
        .draw_series(DashedLineSeries::new(rec.x_d.iter().filter(|p| inside(p)).map(|p| (p.x, p.z, p.y)).collect::<Vec<_>>(), 10, 6, DESIRED.stroke_width(2)))
        .map_err(err)?
        .label("desired")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], DESIRED.stroke_width(3)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, 15))
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// Names of the per-run figures of the paper's layout (Figs. 4–8 / 9–13), in [`run_figures`]
/// order; Python's `mstfl.plot` has one function per name and `paper_figures` uses the same keys.
pub const RUN_FIGURES: [&str; 5] = ["cartesian_path", "cartesian_error", "joint_tracking", "joint_error", "torque"];

/// Names of the per-run figures beyond the paper's ([`run_figures`] writes them after
/// [`RUN_FIGURES`]): `reaching_tde`, the reaching factor `Q` and the TDE estimate `ĥ` over time.
pub const RUN_FIGURES_EXTRA: [&str; 1] = ["reaching_tde"];

/// A figure to render: its path and the function that renders it to a given path.
pub type FigureJob<'a> = (PathBuf, Box<dyn FnOnce(&Path) -> Result<(), PlotError> + 'a>);

/// The per-run figures of [`run_figures`] as jobs (path, renderer), for a caller that writes
/// them its own way (e.g. through a run directory's manifest). Paths are
/// `<dir>/<stem>_<figure>.png`, figure ∈ [`RUN_FIGURES`] then [`RUN_FIGURES_EXTRA`].
pub fn run_figure_jobs<'a, const N: usize>(rec: &'a Recording<N>, dir: &Path, stem: &str, label: &str) -> Vec<FigureJob<'a>> {
    let p = |f: &str| dir.join(format!("{stem}_{f}.png"));
    let l = label.to_string();
    let (l0, l1, l2, l3, l4, l5) = (l.clone(), l.clone(), l.clone(), l.clone(), l.clone(), l);
    vec![
        (p(RUN_FIGURES[0]), Box::new(move |path: &Path| cartesian_path(rec, path, &format!("Cartesian path, {l0}")))),
        (p(RUN_FIGURES[1]), Box::new(move |path: &Path| cartesian_errors(rec, path, &format!("Cartesian tracking error, {l1}")))),
        (p(RUN_FIGURES[2]), Box::new(move |path: &Path| joint_tracking(rec, path, &format!("Joint tracking, {l2}")))),
        (p(RUN_FIGURES[3]), Box::new(move |path: &Path| joint_errors(rec, path, &format!("Joint tracking error, {l3}")))),
        (p(RUN_FIGURES[4]), Box::new(move |path: &Path| torques(rec, path, &format!("Control input, {l4}")))),
        (p(RUN_FIGURES_EXTRA[0]), Box::new(move |path: &Path| reaching_and_tde(rec, path, &format!("Reaching factor Q and TDE estimate ĥ, {l5}")))),
    ]
}

/// All per-run figures into `dir` (created if missing), named `<stem>_<figure>.png` with
/// figure ∈ [`RUN_FIGURES`] then [`RUN_FIGURES_EXTRA`], each written atomically
/// ([`crate::atomic::render_atomic`]).
/// `label` (e.g. `"MSTFLTDC, subject A"`) goes into every title. Returns the paths written.
pub fn run_figures<const N: usize>(rec: &Recording<N>, dir: &Path, stem: &str, label: &str) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(err)?;
    let mut out = Vec::new();
    for (path, render) in run_figure_jobs(rec, dir, stem, label) {
        crate::atomic::render_atomic(&path, render).map_err(err)?;
        out.push(path);
    }
    Ok(out)
}
