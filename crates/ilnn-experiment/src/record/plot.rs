//! SVG figures (plotters' SVG backend: text stays text, no fonts needed): learning curves and horizons.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{ExperimentError, Result};
use crate::record::curve::Curve;
use crate::record::run_folder;
use crate::record::tracked::Tracked;

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for ExperimentError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        ExperimentError::Output(format!("cannot draw a plot: {e}"))
    }
}

const COLOURS: [RGBColor; 12] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(0, 0, 0),
    RGBColor(255, 187, 120),
];

/// Draw a labelled line series on a chart, with its legend swatch.
macro_rules! line {
    ($chart:expr, $points:expr, $colour:expr, $width:expr, $label:expr) => {{
        let colour = $colour;
        $chart
            .draw_series(LineSeries::new($points, colour.stroke_width($width)))?
            .label($label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width($width)));
    }};
}

/// Draw the legend box of a chart.
macro_rules! legend {
    ($chart:expr) => {
        $chart
            .configure_series_labels()
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?
    };
}

/// Max error against trial (log scale, in the unit of the curves' tracked coordinates), and optionally the
/// horizon against trial below it.
pub fn learning_curves(curves: &[Curve], with_horizon: bool, title: &str, out: &Path) -> Result<()> {
    let tracked = curves.first().map_or(Tracked::Joints, |c| c.tracked);
    let (sym, unit) = (tracked.symbol(), tracked.unit());
    let height = if with_horizon { 760 } else { 460 };
    let root = SVGBackend::new(out, (820, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = if with_horizon { root.split_vertically(460) } else { (root.clone(), root.clone()) };
    let (trials, lo, hi) = error_axes(curves.iter());
    let mut chart = ChartBuilder::on(&top)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0usize..trials, (lo..hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("trial")
        .y_desc(format!("max |{sym}_d − {sym}| ({unit})"))
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 14))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    for (i, c) in curves.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(c.error.iter().filter(|p| positive(p.1)).copied(), colour.stroke_width(2)))?
            .label(c.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    if with_horizon {
        let hmax = curves.iter().flat_map(|c| c.horizon.iter().map(|p| p.1)).max().unwrap_or(1).max(1);
        let mut h = ChartBuilder::on(&bottom)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0usize..trials, 0usize..hmax + hmax / 20 + 1)?;
        h.configure_mesh()
            .x_desc("trial")
            .y_desc("horizon H (samples)")
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 14))
            .draw()?;
        for (i, c) in curves.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            line!(h, c.horizon.iter().copied(), colour, 2, c.label.clone());
        }
        legend!(h);
    }
    root.present().map_err(|e| ExperimentError::Output(format!("cannot write `{}`: {e}", out.display())))?;
    Ok(())
}

/// Whether `v` can be drawn on a log axis.
fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// The axes of learning curves: the last trial (at least 1), and the log-scale error range from half the
/// lowest drawable error to twice the highest (1e-6 to 1 when none is drawable).
fn error_axes<'a>(curves: impl Iterator<Item = &'a Curve>) -> (usize, f64, f64) {
    let (mut trials, mut lo, mut hi) = (1, f64::INFINITY, 0.0f64);
    for &(trial, e) in curves.flat_map(|c| c.error.iter()) {
        trials = trials.max(trial);
        if positive(e) {
            (lo, hi) = (lo.min(e), hi.max(e));
        }
    }
    if lo.is_finite() && hi > 0.0 { (trials, lo / 2.0, hi * 2.0) } else { (trials, 1e-6, 1.0) }
}

/// One panel of [`learning_curve_grid`]: a title and its curves, each with its colour's index (so that one
/// controller has one colour on every panel).
pub struct Panel {
    /// The panel's title (an arm).
    pub title: String,
    /// `(colour index, curve)`.
    pub curves: Vec<(usize, Curve)>,
}

/// A grid of learning-curve panels (max error against trial, log scale, each in its curves' unit), three
/// across.
pub fn learning_curve_grid(panels: &[Panel], out: &Path) -> Result<()> {
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(cols).max(1);
    let root = SVGBackend::new(out, (480 * cols as u32, 380 * rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    for (panel, area) in panels.iter().zip(root.split_evenly((rows, cols))) {
        let (trials, lo, hi) = error_axes(panel.curves.iter().map(|(_, c)| c));
        let tracked = panel.curves.first().map_or(Tracked::Joints, |(_, c)| c.tracked);
        let mut chart = ChartBuilder::on(&area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(56)
            .build_cartesian_2d(0usize..trials, (lo..hi).log_scale())?;
        chart
            .configure_mesh()
            .x_desc("trial")
            .y_desc(format!("max error ({})", tracked.unit()))
            .axis_desc_style(("sans-serif", 13))
            .label_style(("sans-serif", 11))
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .draw()?;
        for (colour, c) in &panel.curves {
            let colour = COLOURS[colour % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    c.error.iter().filter(|p| positive(p.1)).copied(),
                    colour.stroke_width(2),
                ))?
                .label(c.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], colour.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 10))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()?;
    }
    root.present().map_err(|e| ExperimentError::Output(format!("cannot write `{}`: {e}", out.display())))?;
    Ok(())
}

/// At most about 1500 points of `n` (every `step`-th, and the last).
fn stride(n: usize) -> usize {
    n.div_ceil(1500).max(1)
}

fn indices(n: usize) -> impl Iterator<Item = usize> {
    let s = stride(n);
    (0..n).step_by(s).chain((n > 0 && !(n - 1).is_multiple_of(s)).then_some(n - 1))
}

/// One panel of a quantity against time (s) on `[0, t_end]`, with labelled axes.
fn time_panel<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    t_end: f64,
    (lo, hi): (f64, f64),
    y_desc: &str,
) -> Result<
    ChartContext<
        'a,
        SVGBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
> {
    let mut c = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end, lo..hi)?;
    c.configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_desc)
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 13))
        .draw()?;
    Ok(c)
}

/// Per-trial traces to draw: `(label, trace)`.
pub type Traces<'a> = [(String, &'a ilnn_core::Trace)];

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    (lo - pad, hi + pad)
}

/// `tracking.svg` (q_d and q of each tracked coordinate over time), `error.svg` (max_j |q_d − q| over
/// time, log) and `torque.svg` (u of each input over time) for the given trials, into the files `out`
/// names; `p` and m instead of `q` and rad in task space.
pub fn trace_plots(
    traces: &Traces<'_>,
    title: &str,
    tracked: Tracked,
    out: impl Fn(&str) -> std::path::PathBuf,
) -> Result<()> {
    let Some((_, first)) = traces.first() else { return Ok(()) };
    let t_end = traces.iter().map(|(_, tr)| tr.samples()).max().unwrap_or(1) as f64 * first.period;
    tracking_plot(traces, title, tracked, t_end, &out(run_folder::TRACKING_PLOT))?;
    error_plot(traces, title, tracked, t_end, &out(run_folder::ERROR_PLOT))?;
    torque_plot(traces, title, t_end, &out(run_folder::TORQUE_PLOT))
}

/// `tracking.svg`: one panel per tracked coordinate, `q_d` of the first trace and `q` of each, up to
/// `t_end` s.
fn tracking_plot(traces: &Traces<'_>, title: &str, tracked: Tracked, t_end: f64, path: &Path) -> Result<()> {
    let (sym, unit) = (tracked.symbol(), tracked.unit());
    let Some((_, first)) = traces.first() else { return Ok(()) };
    let (dof, t) = (first.tracked, first.period);
    let root = SVGBackend::new(path, (900, 60 + 260 * dof as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(&format!("{title}: tracking"), ("sans-serif", 20))?;
    for (j, area) in root.split_evenly((dof, 1)).iter().enumerate() {
        let (lo, hi) = span(traces.iter().flat_map(|(_, tr)| {
            (0..tr.samples()).flat_map(move |k| [tr.q[k * tr.tracked + j], tr.q_des[k * tr.tracked + j]])
        }));
        let mut c = time_panel(area, t_end, (lo, hi), &format!("{} ({unit})", tracked.coordinate(j)))?;
        let n0 = first.samples();
        line!(c, indices(n0).map(|k| (k as f64 * t, first.q_des[k * dof + j])), BLACK, 3, format!("{sym}_d"));
        for (i, (label, tr)) in traces.iter().enumerate() {
            let colour = COLOURS[(i + 1) % COLOURS.len()];
            line!(
                c,
                indices(tr.samples()).map(|k| (k as f64 * t, tr.q[k * dof + j])),
                colour,
                2,
                format!("{sym}, {label}")
            );
        }
        legend!(c);
    }
    root.present()?;
    Ok(())
}

/// `error.svg`: `max_j |q_d − q|` of each trace over time, on a log scale.
fn error_plot(traces: &Traces<'_>, title: &str, tracked: Tracked, t_end: f64, path: &Path) -> Result<()> {
    let (sym, unit) = (tracked.symbol(), tracked.unit());
    let Some((_, first)) = traces.first() else { return Ok(()) };
    let t = first.period;
    let root = SVGBackend::new(path, (900, 420)).into_drawing_area();
    root.fill(&WHITE)?;
    let err = |tr: &ilnn_core::Trace, k: usize| {
        (0..tr.tracked).map(|j| (tr.q_des[k * tr.tracked + j] - tr.q[k * tr.tracked + j]).abs()).fold(0.0, f64::max)
    };
    let hi = traces.iter().flat_map(|(_, tr)| (0..tr.samples()).map(move |k| err(tr, k))).fold(1e-12, f64::max) * 2.0;
    let lo = (hi * 1e-6).max(1e-12);
    let mut c = ChartBuilder::on(&root)
        .caption(format!("{title}: error over time"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(75)
        .build_cartesian_2d(0.0..t_end, (lo..hi).log_scale())?;
    c.configure_mesh()
        .x_desc("time (s)")
        .y_desc(format!("max_j |{sym}_d − {sym}| ({unit})"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 13))
        .draw()?;
    for (i, (label, tr)) in traces.iter().enumerate() {
        let colour = COLOURS[(i + 1) % COLOURS.len()];
        line!(c, indices(tr.samples()).map(|k| (k as f64 * t, err(tr, k).max(lo))), colour, 2, label.clone());
    }
    legend!(c);
    root.present()?;
    Ok(())
}

/// `torque.svg`: one panel per input, `u` of each trace over time.
fn torque_plot(traces: &Traces<'_>, title: &str, t_end: f64, path: &Path) -> Result<()> {
    let Some((_, first)) = traces.first() else { return Ok(()) };
    let (m, t) = (first.m, first.period);
    let root = SVGBackend::new(path, (900, 60 + 240 * m as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(&format!("{title}: torque"), ("sans-serif", 20))?;
    for (j, area) in root.split_evenly((m, 1)).iter().enumerate() {
        let (lo, hi) = span(traces.iter().flat_map(|(_, tr)| tr.u.iter().skip(j).step_by(tr.m.max(1)).copied()));
        let mut c = time_panel(area, t_end, (lo, hi), &format!("τ{j} (N·m)"))?;
        for (i, (label, tr)) in traces.iter().enumerate() {
            let colour = COLOURS[(i + 1) % COLOURS.len()];
            let n = tr.u.len() / tr.m.max(1);
            line!(c, indices(n).map(|k| (k as f64 * t, tr.u[k * tr.m + j])), colour, 2, label.clone());
        }
        legend!(c);
    }
    root.present()?;
    Ok(())
}

/// `path.svg`: the tracked 2D path, desired against achieved (first and last trial), equal axis scales.
pub fn path_plot(traces: &Traces<'_>, title: &str, axes: [&str; 2], out: &std::path::Path) -> Result<()> {
    let Some((_, first)) = traces.first() else { return Ok(()) };
    if first.tracked != 2 {
        return Ok(());
    }
    let all = || traces.iter().flat_map(|(_, t)| t.q.iter().chain(&t.q_des).copied().collect::<Vec<_>>());
    let xs = span(all().step_by(2));
    let ys = span(all().skip(1).step_by(2));
    let half = ((xs.1 - xs.0).max(ys.1 - ys.0)) / 2.0;
    let (cx, cy) = ((xs.0 + xs.1) / 2.0, (ys.0 + ys.1) / 2.0);
    let root = SVGBackend::new(out, (640, 640)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut c = ChartBuilder::on(&root)
        .caption(format!("{title}: end-effector path"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(cx - half..cx + half, cy - half..cy + half)?;
    c.configure_mesh()
        .x_desc(format!("{} (m)", axes[0]))
        .y_desc(format!("{} (m)", axes[1]))
        .axis_desc_style(("sans-serif", 15))
        .label_style(("sans-serif", 13))
        .draw()?;
    let n0 = first.samples();
    line!(c, indices(n0).map(|k| (first.q_des[2 * k], first.q_des[2 * k + 1])), BLACK, 4, "desired");
    for (i, (label, tr)) in traces.iter().enumerate() {
        let colour = COLOURS[(i + 1) % COLOURS.len()];
        line!(
            c,
            indices(tr.samples()).map(|k| (tr.q[2 * k], tr.q[2 * k + 1])),
            colour,
            2,
            format!("achieved, {label}")
        );
    }
    legend!(c);
    root.present()?;
    Ok(())
}
