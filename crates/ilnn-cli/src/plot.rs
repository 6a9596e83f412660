//! SVG figures (plotters' SVG backend: text stays text, no fonts needed): learning curves and horizons.

use std::path::Path;

use anyhow::Context;
use plotters::prelude::*;

/// One run's per-trial series.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// `(trial, max_abs_error)`.
    pub error: Vec<(usize, f64)>,
    /// `(trial, horizon)`.
    pub horizon: Vec<(usize, usize)>,
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// Read `trials.csv` of a run folder into a curve labelled with the folder's name.
pub fn read_curve(dir: &Path) -> anyhow::Result<Curve> {
    let path = dir.join("trials.csv");
    let mut rdr = csv::Reader::from_path(&path).with_context(|| format!("cannot read `{}`", path.display()))?;
    let header = rdr.headers()?.clone();
    let col = |n: &str| {
        header.iter().position(|h| h == n).ok_or_else(|| anyhow::anyhow!("`{}` has no column {n}", path.display()))
    };
    let (ct, ch, ce) = (col("trial")?, col("horizon")?, col("max_abs_error")?);
    let mut c = Curve {
        label: dir.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        error: vec![],
        horizon: vec![],
    };
    for rec in rdr.records() {
        let rec = rec?;
        let t: usize = rec[ct].parse()?;
        c.error.push((t, rec[ce].parse()?));
        c.horizon.push((t, rec[ch].parse()?));
    }
    Ok(c)
}

/// Max error against trial (log scale), and optionally the horizon against trial below it.
pub fn learning_curves(curves: &[Curve], with_horizon: bool, title: &str, out: &Path) -> anyhow::Result<()> {
    let height = if with_horizon { 760 } else { 460 };
    let root = SVGBackend::new(out, (820, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = if with_horizon { root.split_vertically(460) } else { (root.clone(), root.clone()) };
    let trials = curves.iter().flat_map(|c| c.error.iter().map(|p| p.0)).max().unwrap_or(1).max(1);
    let positive = |v: f64| v.is_finite() && v > 0.0;
    let lo =
        curves.iter().flat_map(|c| c.error.iter().map(|p| p.1)).filter(|v| positive(*v)).fold(f64::INFINITY, f64::min);
    let hi = curves.iter().flat_map(|c| c.error.iter().map(|p| p.1)).filter(|v| positive(*v)).fold(0.0, f64::max);
    let (lo, hi) = if lo.is_finite() && hi > 0.0 { (lo / 2.0, hi * 2.0) } else { (1e-6, 1.0) };
    let mut chart = ChartBuilder::on(&top)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0usize..trials, (lo..hi).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("trial")
        .y_desc("max |q_d − q| (rad)")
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
            h.draw_series(LineSeries::new(c.horizon.iter().copied(), colour.stroke_width(2)))?
                .label(c.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        h.configure_series_labels()
            .label_font(("sans-serif", 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    root.present().with_context(|| format!("cannot write `{}`", out.display()))?;
    Ok(())
}
