//! A run's learning curve (max error and horizon per trial), built in bounded memory or read from a run
//! folder's `trials.csv`.

use std::path::Path;

use crate::error::{Result, input};
use crate::record::tracked::Tracked;

/// One run's per-trial series.
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// `(trial, max_abs_error)`.
    pub error: Vec<(usize, f64)>,
    /// `(trial, horizon)`.
    pub horizon: Vec<(usize, usize)>,
    /// What the errors are of (their unit on the axis).
    pub tracked: Tracked,
}

/// Most trials a learning curve draws one by one. A longer run is cut into buckets of consecutive trials,
/// each drawn by its lowest and its highest error (the envelope a plot of every trial shows at this width)
/// and its last horizon, so drawing it takes memory bounded whatever the number of trials.
pub const CURVE_POINTS: usize = 2000;

/// Builds a [`Curve`] one trial at a time in bounded memory (at most about 2 × [`CURVE_POINTS`] points).
pub struct CurveBuilder {
    curve: Curve,
    bucket: usize,
    seen: usize,
    lo: (usize, f64),
    hi: (usize, f64),
    horizon: (usize, usize),
}

impl CurveBuilder {
    /// A curve of `trials` trials in all.
    pub fn new(label: String, tracked: Tracked, trials: usize) -> Self {
        Self {
            curve: Curve { label, error: vec![], horizon: vec![], tracked },
            bucket: trials.div_ceil(CURVE_POINTS).max(1),
            seen: 0,
            lo: (0, f64::INFINITY),
            hi: (0, f64::NEG_INFINITY),
            horizon: (0, 0),
        }
    }

    /// The next trial's error and horizon.
    pub fn push(&mut self, trial: usize, error: f64, horizon: usize) {
        if error < self.lo.1 || self.seen == 0 {
            self.lo = (trial, error);
        }
        if error > self.hi.1 || self.seen == 0 {
            self.hi = (trial, error);
        }
        self.horizon = (trial, horizon);
        self.seen += 1;
        if self.seen == self.bucket {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if self.seen == 0 {
            return;
        }
        let (a, b) = if self.lo.0 <= self.hi.0 { (self.lo, self.hi) } else { (self.hi, self.lo) };
        self.curve.error.push(a);
        if b.0 != a.0 {
            self.curve.error.push(b);
        }
        self.curve.horizon.push(self.horizon);
        self.seen = 0;
    }

    /// The curve.
    pub fn finish(mut self) -> Curve {
        self.flush();
        self.curve
    }
}

/// Read `trials.csv` of a run folder into a curve labelled with the folder's name (what it tracks from its
/// `summary.json`, joints where that does not say).
pub fn read_curve(dir: &Path) -> Result<Curve> {
    let path = dir.join(crate::record::run_folder::TRIALS);
    let bad = |e: &dyn std::fmt::Display| input!(Folder; "cannot read `{}`: {e}", path.display());
    let mut rdr = csv::Reader::from_path(&path).map_err(|e| bad(&e))?;
    let header = rdr.headers().map_err(|e| bad(&e))?.clone();
    let col = |n: &str| {
        header.iter().position(|h| h == n).ok_or_else(|| input!(Folder; "`{}` has no column {n}", path.display()))
    };
    let (ct, ch, ce) = (col("trial")?, col("horizon")?, col("max_abs_error")?);
    let mut c = Curve {
        label: dir.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        error: vec![],
        horizon: vec![],
        tracked: std::fs::read(dir.join(crate::record::run_folder::SUMMARY))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .and_then(|v| serde_json::from_value(v["tracked"].clone()).ok())
            .unwrap_or(Tracked::Joints),
    };
    for rec in rdr.records() {
        let rec = rec.map_err(|e| bad(&e))?;
        let t: usize = rec[ct].parse().map_err(|e| bad(&e))?;
        c.error.push((t, rec[ce].parse().map_err(|e| bad(&e))?));
        c.horizon.push((t, rec[ch].parse().map_err(|e| bad(&e))?));
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_curve_keeps_each_buckets_envelope_and_a_short_one_every_trial() {
        let e = |i: usize| 1.0 / (1.0 + i as f64) * (1.0 + 0.5 * ((i * 7919) % 13) as f64);
        let n = 10 * CURVE_POINTS + 3;
        let mut b = CurveBuilder::new("x".into(), Tracked::Joints, n);
        (0..n).for_each(|i| b.push(i, e(i), i / 100));
        let c = b.finish();
        assert!(c.error.len() <= 2 * CURVE_POINTS + 2 && c.horizon.len() <= CURVE_POINTS + 1, "{}", c.error.len());
        // Every bucket of 11 trials is drawn by its own extremes, in trial order.
        for (k, chunk) in (0..n).collect::<Vec<_>>().chunks(11).enumerate() {
            let lo = chunk.iter().map(|&i| e(i)).fold(f64::INFINITY, f64::min);
            let hi = chunk.iter().map(|&i| e(i)).fold(0.0, f64::max);
            let drawn: Vec<f64> = c.error.iter().filter(|p| chunk.contains(&p.0)).map(|p| p.1).collect();
            assert!(drawn.contains(&lo) && drawn.contains(&hi), "bucket {k}: {drawn:?}");
        }
        assert!(c.error.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(c.horizon.last(), Some(&(n - 1, (n - 1) / 100)));
        let mut short = CurveBuilder::new("y".into(), Tracked::Joints, 5);
        (0..5).for_each(|i| short.push(i, e(i), 3));
        let c = short.finish();
        assert_eq!(c.error, (0..5).map(|i| (i, e(i))).collect::<Vec<_>>());
        assert_eq!(c.horizon, (0..5).map(|i| (i, 3)).collect::<Vec<_>>());
    }
}
