//! The motion's own frequency band: where a reference's acceleration has its energy.
//!
//! The error of a trial is driven by what the loop has not yet learned of the motion, and the motion's
//! content sits at the low harmonics of the trial: a minimum-jerk move over `N` samples has 99.9 % of its
//! acceleration's energy in the first three harmonics of `2π/N`, the cycloidal `rest_to_rest` move all of
//! it in the first, a reference of `m` sine periods in its `m`-th. The contraction the loop model predicts for a run (and that the gain choice on
//! the plant minimises, [`crate::analysis::plant_gains`]) is its worst over that band,
//!
//! ```text
//! 0 < θ ≤ θ_max = H · 2π/N,   H = the least h ≥ 1 with Σ_{k=1..h} |A_k|² ≥ MOTION_ENERGY · Σ_{k≥1} |A_k|²
//! ```
//!
//! with `A_k` the `k`-th DFT coefficient of the acceleration samples `q̇_d(k+1) − q̇_d(k)` of every
//! coordinate (the mean left out; the total from Parseval's theorem, so only the harmonics up to `H` are
//! computed, at most [`MAX_HARMONICS`]).

use std::f64::consts::PI;

use crate::problem::reference::Reference;

/// Fraction of the acceleration's energy the band holds.
pub const MOTION_ENERGY: f64 = 0.999;
/// Most harmonics of the trial the band spans (a reference whose content lies higher gets this many).
pub const MAX_HARMONICS: usize = 64;

impl Reference {
    /// The number of harmonics `H` of the motion's band (module documentation): at least 1, at most
    /// [`MAX_HARMONICS`] and `N/2`.
    ///
    /// ```
    /// use ilnn_core::Reference;
    /// // Three full periods of a sine over N = 600 samples: the acceleration is the third harmonic.
    /// let (n, t) = (600, 0.01);
    /// let w = 3.0 * 2.0 * std::f64::consts::PI / (n as f64 * t);
    /// let q: Vec<f64> = (0..=n).map(|k| (w * k as f64 * t).sin()).collect();
    /// let qd: Vec<f64> = (0..=n).map(|k| w * (w * k as f64 * t).cos()).collect();
    /// let r = Reference { period: t, tracked: 1, q, qd };
    /// assert_eq!(r.motion_harmonics(), 3);
    /// ```
    pub fn motion_harmonics(&self) -> usize {
        let (n, dof) = (self.intervals(), self.tracked);
        let cap = MAX_HARMONICS.min(n / 2).max(1);
        // The acceleration samples of each coordinate, mean removed.
        let acc: Vec<Vec<f64>> = (0..dof)
            .map(|j| {
                let a: Vec<f64> = (0..n).map(|k| self.qd[(k + 1) * dof + j] - self.qd[k * dof + j]).collect();
                let mean = a.iter().sum::<f64>() / n.max(1) as f64;
                a.into_iter().map(|v| v - mean).collect()
            })
            .collect();
        // Parseval: Σ_k |A_k|² over k = 1..N−1 is N Σ_n a_n² (the mean, k = 0, removed).
        let total: f64 = acc.iter().flatten().map(|v| v * v).sum::<f64>() * n as f64;
        if !(total.is_finite() && total > 0.0) {
            return 1;
        }
        let mut held = 0.0;
        for h in 1..=cap {
            let theta = 2.0 * PI * h as f64 / n as f64;
            for a in &acc {
                let (re, im) = a.iter().enumerate().fold((0.0, 0.0), |(re, im), (k, v)| {
                    let (s, c) = (theta * k as f64).sin_cos();
                    (re + v * c, im - v * s)
                });
                // A real signal's harmonics h and N − h hold the same energy.
                let pair = if 2 * h == n { 1.0 } else { 2.0 };
                held += pair * (re * re + im * im);
            }
            if held >= MOTION_ENERGY * total {
                return h;
            }
        }
        cap
    }

    /// The upper edge `θ_max = H · 2π/N` of the motion's band, in radians per sample.
    pub fn motion_band(&self) -> f64 {
        self.motion_harmonics() as f64 * 2.0 * PI / self.intervals().max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::ReferenceSpec;

    #[test]
    fn a_minimum_jerk_move_lives_in_its_first_three_harmonics() {
        // Independent figure: the DFT of the minimum-jerk acceleration 60 s⁻² (t − 3t² + 2t³)·T over N samples
        // holds 99.74 % (N = 150) and 99.83 % (N = 3000) of its energy in harmonics 1–2 and 99.92 % and
        // 99.96 % in 1–3 (numpy's FFT).
        for period in [0.02, 0.001] {
            let r =
                ReferenceSpec::MinimumJerk { waypoints: vec![vec![0.0, 0.0], vec![1.0, -0.8]], durations: vec![3.0] }
                    .build(period, Path::new("."))
                    .unwrap();
            assert_eq!(r.motion_harmonics(), 3, "T = {period}");
            let n = r.intervals() as f64;
            assert!((r.motion_band() - 3.0 * 2.0 * std::f64::consts::PI / n).abs() < 1e-15);
        }
        // The cycloidal rest-to-rest move's acceleration is one sine over the trial: the fundamental alone.
        let r = ReferenceSpec::RestToRest { duration: 3.0, start: vec![0.0], goal: vec![1.0] }
            .build(0.01, Path::new("."))
            .unwrap();
        assert_eq!(r.motion_harmonics(), 1);
    }

    #[test]
    fn a_reference_at_rest_has_the_fundamental_alone() {
        let r = crate::Reference { period: 0.01, tracked: 2, q: vec![0.5; 202], qd: vec![0.0; 202] };
        assert_eq!(r.motion_harmonics(), 1);
    }
}
