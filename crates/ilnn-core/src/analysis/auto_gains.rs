//! Automatic gains: the ILNN's `Λ`, `K_p`, `K_d`, `Γ`, `Γ_f` chosen from the sample period and the plant's
//! input matrix, so that an experiment that does not set them learns at whatever rate its model samples.
//!
//! The gains are one family in a bandwidth `ω` (1/s):
//!
//! ```text
//! Λ = ω,   K_p = ω²,   K_d = 2ω,   Γ = Γ_f = 2.5 ω
//! ```
//!
//! (`K_p`, `K_d` critically damped at `ω`, as in the demo's hand-tuned set `Λ = 20`, `K_p = 400`,
//! `K_d = 40`; the learning gains make the low-frequency contraction `1 − ΛL/(K_p + ΛC_0) = 1/6` whatever
//! `ω`, for the constant basis and accumulation kernels). The ratio `Γ/ω = 2.5` was chosen by measurement
//! over the peer arms and the project's own (docs/own-arm.md): 7.5, the demo's old ratio, learned as fast
//! on stiff arms but took 2.4 times as many trials on dm_control's damped manipulator, whose joint damping
//! the linear model does not see. A gain the user gave keeps its value; only the others follow `ω`.
//!
//! [`choose_gains`] takes the largest `ω` for which, at every posture given (the caller samples the
//! reference), the linearised loop of [`crate::analysis::margin`] with `A_p = T G(q_p) Ĝ_0⁺` has
//! - a trial-to-trial contraction `≤` [`Safety::contraction`] (default 0.9), and
//! - a stable feedback within a trial with [`Safety::gain_margin`] (default 2, i.e. 6 dB) to spare: the
//!   closed-loop poles stay inside the unit circle with every gain (equivalently `A_p`) doubled.
//!
//! The contraction is close to 1 for very small `ω` too (the Nyquist mode then barely contracts), so the
//! feasible `ω` form an interval; the search scans a geometric grid of `ωT` from the top down (a bounded
//! number of margin evaluations: [`OMEGA_STEPS`] on a coarse frequency grid, then [`REFINE_STEPS`]
//! bisections and a check on the full grid). When no `ω` meets the safety factor, the one with the smallest
//! contraction among those with a stable feedback is taken and [`GainChoice::within_safety`] is false.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::analysis::margin::{
    GRID, LoopGains, SampleRateMargin, hand_contraction_exceeds, hand_margin_down_to, margin_on_grid, pole_radius,
};
use crate::coordinates::{Sign, per_coordinate};
use crate::error::CoreError;
use crate::ilnn::IlnnSettings;
pub use crate::ilnn::gains::GainOverrides;
use crate::ilnn::gains::Gains;
use crate::problem::reference::Reference;

/// Ratio `Γ/ω` (and `Γ_f/ω`) of the family.
pub const LEARNING_PER_OMEGA: f64 = 2.5;

/// Points of the geometric `ωT` grid scanned, from [`OMEGA_T_MAX`] down to [`OMEGA_T_MIN`].
pub const OMEGA_STEPS: usize = 64;
/// Largest `ωT` scanned.
pub const OMEGA_T_MAX: f64 = 0.5;
/// Smallest `ωT` scanned.
pub const OMEGA_T_MIN: f64 = 1e-4;
/// Bisections between the last feasible and the first infeasible grid point.
pub const REFINE_STEPS: usize = 8;
/// Frequencies of the coarse grid used while searching.
pub const SEARCH_GRID: usize = 256;
/// Frequencies of the coarser grid that ranks every `ω` when none is feasible (the reported margin is
/// still computed on the full grid).
pub const FALLBACK_GRID: usize = 64;

/// The safety factor the automatic gains keep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Safety {
    /// Largest trial-to-trial contraction accepted at any posture. Default 0.9.
    pub contraction: f64,
    /// Factor on the loop gain at which the feedback within a trial must still be stable. Default 2.
    pub gain_margin: f64,
}

impl Default for Safety {
    fn default() -> Self {
        Self { contraction: 0.9, gain_margin: 2.0 }
    }
}

/// The gains chosen, with the margin they keep (the worst over the postures checked).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainChoice {
    /// The bandwidth `ω` of the family, 1/s.
    pub omega: f64,
    /// The gains, one value per tracked coordinate (written flat: `lambda`, `kp`, … beside `omega`).
    #[serde(flatten)]
    pub gains: Gains,
    /// The keys that were chosen (the others were given).
    pub chosen: Vec<String>,
    /// The worst contraction and pole radius over the postures, on the full frequency grid.
    pub margin: SampleRateMargin,
    /// Postures checked.
    pub postures: usize,
    /// Whether the safety factor holds; false when no `ω` met it (the least bad one is used).
    pub within_safety: bool,
    /// The safety factor aimed at.
    pub safety: Safety,
}

impl GainChoice {
    /// The choice of the gain vectors `g = (Λ, K_p, K_d, Γ, Γ_f)` at `omega`, the keys not `given` chosen.
    pub(crate) fn of(
        omega: f64,
        gains: Gains,
        given: &GainOverrides,
        margin: SampleRateMargin,
        postures: usize,
        within_safety: bool,
        safety: Safety,
    ) -> Self {
        Self { omega, gains, chosen: given.chosen_keys(), margin, postures, within_safety, safety }
    }

    /// One line for the console: the sample period, what was chosen, the gains and the margin.
    pub fn report(&self, period: f64) -> String {
        let what = if self.chosen.len() == 5 { String::new() } else { format!(" ({} chosen)", self.chosen.join(", ")) };
        format!("gains for T = {period} s{what}: {}", self.describe())
    }

    /// One line: the gains and the margin.
    pub fn describe(&self) -> String {
        let first = |v: &[f64]| if v.iter().all(|x| *x == v[0]) { format!("{:.4}", v[0]) } else { format!("{v:.4?}") };
        format!(
            "ω = {:.3} 1/s: Λ = {}, K_p = {}, K_d = {}, Γ = {}, Γ_f = {}; worst over {} postures: contraction {:.3}, \
             pole radius {:.4}",
            self.omega,
            first(&self.gains.lambda),
            first(&self.gains.kp),
            first(&self.gains.kd),
            first(&self.gains.gamma),
            first(&self.gains.gamma_f),
            self.postures,
            self.margin.contraction,
            self.margin.pole_radius
        )
    }
}

/// The family's gains at `ω` with the given ones kept, as per-coordinate vectors `(Λ, K_p, K_d, Γ, Γ_f)`.
fn family(omega: f64, given: &GainOverrides, n: usize) -> Result<Gains, CoreError> {
    family_with(omega, LEARNING_PER_OMEGA, 1.0, given, n)
}

/// [`family`] with `Γ = Γ_f = ratio · ω` instead of [`LEARNING_PER_OMEGA`] and `Λ = lambda_ratio · ω` instead
/// of `ω` (the feedback `K_p = ω²`, `K_d = 2ω` unchanged).
pub(crate) fn family_with(
    omega: f64,
    ratio: f64,
    lambda_ratio: f64,
    given: &GainOverrides,
    n: usize,
) -> Result<Gains, CoreError> {
    let auto = Gains {
        lambda: lambda_ratio * omega,
        kp: omega * omega,
        kd: 2.0 * omega,
        gamma: ratio * omega,
        gamma_f: ratio * omega,
    };
    let g = given.clone().zip(auto).map(|key, (v, auto)| match v {
        Some(v) => per_coordinate(key, &v, n, Sign::Any),
        None => Ok(vec![auto; n]),
    });
    Ok(Gains { lambda: g.lambda?, kp: g.kp?, kd: g.kd?, gamma: g.gamma?, gamma_f: g.gamma_f? })
}

/// Loop gains of the margin for gain vectors `g = (Λ, K_p, K_d, Γ, Γ_f)`, kernels `kv = (F(0), F(1), F_f(0),
/// F_f(1))`, `p2 = ‖φ‖²`: `C_0 = Γ F(0) + Γ_f F_f(0) p2`, `L = Γ F(1) + Γ_f F_f(1) p2` (the one place of that formula).
pub(crate) fn loop_gains(g: &Gains, kv: [f64; 4], p2: f64, lead: usize, velocity_weight: f64) -> LoopGains {
    let n = g.lambda.len();
    LoopGains {
        lambda: g.lambda.clone(),
        kp: g.kp.clone(),
        kd: g.kd.clone(),
        current: (0..n).map(|r| g.gamma[r] * kv[0] + g.gamma_f[r] * kv[2] * p2).collect(),
        learning: (0..n).map(|r| g.gamma[r] * kv[1] + g.gamma_f[r] * kv[3] * p2).collect(),
        lead,
        velocity_weight,
    }
}

/// The worst contraction over the postures on `grid` frequencies when every posture's feedback is stable
/// (pole radius below 1), `None` when one is not or when some posture's contraction exceeds `beat` (that
/// posture's sweep stops there): the fallback's candidate test, the same decision as [`worst`]'s figures.
fn least_bad_candidate(
    a_list: &[DMatrix<f64>],
    period: f64,
    lg: &LoopGains,
    grid: usize,
    beat: f64,
) -> Result<Option<f64>, CoreError> {
    let mut contraction: f64 = 0.0;
    for a in a_list {
        let m = hand_margin_down_to(a, period, lg, grid, beat)?;
        if m.pole_radius >= 1.0 || m.contraction > beat {
            return Ok(None);
        }
        contraction = contraction.max(m.contraction);
    }
    Ok(Some(contraction))
}

/// [`worst`]'s margin on the full [`GRID`] when every posture keeps `safety` (its contraction at most
/// `safety.contraction`, its feedback stable with the gain margin), else `None`: a posture's sweep stops at
/// the first frequency above the bound (taken from Nyquist down), and the postures at the first that fails.
fn confirmed_margin(
    a_list: &[DMatrix<f64>],
    period: f64,
    lg: &LoopGains,
    safety: Safety,
) -> Result<Option<SampleRateMargin>, CoreError> {
    let mut out: Option<SampleRateMargin> = None;
    for a in a_list {
        if pole_radius(&(a * safety.gain_margin), period, lg).is_none_or(|r| r >= 1.0) {
            return Ok(None);
        }
        let m = hand_margin_down_to(a, period, lg, GRID, safety.contraction)?;
        if m.contraction > safety.contraction {
            return Ok(None);
        }
        out = Some(out.map_or(m, |w| worse_of(w, m)));
    }
    Ok(out)
}

/// The worse of two postures' margins: each figure's maximum, the frequency of the larger contraction.
fn worse_of(w: SampleRateMargin, m: SampleRateMargin) -> SampleRateMargin {
    SampleRateMargin {
        contraction: w.contraction.max(m.contraction),
        at_nyquist_fraction: if m.contraction > w.contraction { m.at_nyquist_fraction } else { w.at_nyquist_fraction },
        pole_radius: w.pole_radius.max(m.pole_radius),
        input_gain: w.input_gain.max(m.input_gain),
        model: w.model,
    }
}

/// Worst margin over the postures on `grid` frequencies, and the worst pole radius with `A` scaled by the
/// gain margin (for the report, and the fallback when nothing is feasible).
fn worst(
    a_list: &[DMatrix<f64>],
    period: f64,
    lg: &LoopGains,
    grid: usize,
    gm: f64,
) -> Result<(SampleRateMargin, f64), CoreError> {
    let mut out: Option<SampleRateMargin> = None;
    let mut scaled_radius: f64 = 0.0;
    for a in a_list {
        let m = margin_on_grid(a, period, lg, grid)?;
        let r = pole_radius(&(a * gm), period, lg).unwrap_or(f64::INFINITY);
        scaled_radius = scaled_radius.max(r);
        out = Some(out.map_or(m, |w| worse_of(w, m)));
    }
    out.map(|m| (m, scaled_radius)).ok_or_else(|| CoreError::Dimension("no posture to check the margin at".into()))
}

/// Choose the gains not given in `given` for `settings` (whose own gain values are ignored where
/// `given` has `None`), the sample period `period` (s) and the loop matrices `a_list` (`A_p = T G(q_p)
/// Ĝ_0⁺`, one per posture, from [`IlnnSettings::loop_input`]). `Ok(None)` when the margin does not apply
/// (literal formulation, decaying kernels) or every gain was given. `velocity_weight` is the plant's
/// [`crate::Plant::velocity_weight`] (1/2 for exact integration).
///
/// ```
/// use ilnn_core::analysis::auto_gains::{GainOverrides, Safety, choose_gains};
/// use ilnn_core::{IlnnConfig, Reference, ReferenceSpec};
/// use ilnn_core::nalgebra::DMatrix;
/// let settings = IlnnConfig::default().validate(1, 1).unwrap();
/// let spec = ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0], goal: vec![1.0] };
/// let mut omega_t = Vec::new();
/// for period in [1e-3, 1e-2] {
///     let reference = spec.build(period, std::path::Path::new(".")).unwrap();
///     // An exact nominal: A = T.
///     let a = DMatrix::from_element(1, 1, period);
///     let c = choose_gains(&settings, &GainOverrides::default(), &reference, &[a], period, 0.5, Safety::default())
///         .unwrap().unwrap();
///     assert!(c.within_safety && c.margin.contraction <= 0.9);
///     omega_t.push(c.omega * period);
/// }
/// // The bandwidth scales with the sample rate: ωT is the same at 1 ms and 10 ms (0.143 for exact
/// // integration, velocity weight 1/2; docs/own-arm.md).
/// assert!((omega_t[0] / omega_t[1] - 1.0).abs() < 1e-3, "{omega_t:?}");
/// assert!((omega_t[0] - 0.143).abs() < 0.002, "{omega_t:?}");
/// ```
pub fn choose_gains(
    settings: &IlnnSettings,
    given: &GainOverrides,
    reference: &Reference,
    a_list: &[DMatrix<f64>],
    period: f64,
    velocity_weight: f64,
    safety: Safety,
) -> Result<Option<GainChoice>, CoreError> {
    if !settings.margin_applies() || given.all_given() {
        return Ok(None);
    }
    if a_list.is_empty() {
        return Err(CoreError::Dimension("the automatic gains need at least one posture".into()));
    }
    let distinct = distinct_postures(a_list);
    let search = Search {
        given,
        n: settings.n,
        kv: settings.kernel_values(),
        p2: settings.basis_norm2(reference)?,
        lead: settings.config.lead,
        velocity_weight,
        a_list: &distinct,
        period,
        safety,
        ratio: (OMEGA_T_MAX / OMEGA_T_MIN).powf(1.0 / (OMEGA_STEPS - 1) as f64),
    };
    let (omega, confirmed) = match search.first_feasible()? {
        Some(s) => search.refine(s)?,
        None => (search.least_bad()?, None),
    };
    let (g, lg) = search.gains_at(omega)?;
    let (within, margin) = match confirmed {
        Some(m) => (true, m),
        None => (false, worst(&distinct, period, &lg, GRID, safety.gain_margin)?.0),
    };
    Ok(Some(GainChoice::of(omega, g, given, margin, a_list.len(), within, safety)))
}

/// The loop matrices of `a_list` with those equal to an earlier one (to 1e-9 relative; a nominal along the
/// path makes every `A_p = T·I`) left out.
fn distinct_postures(a_list: &[DMatrix<f64>]) -> Vec<DMatrix<f64>> {
    let mut distinct: Vec<DMatrix<f64>> = Vec::new();
    for a in a_list {
        let scale = a.amax().max(f64::MIN_POSITIVE);
        if !distinct.iter().any(|d| d.shape() == a.shape() && (d - a).amax() <= 1e-9 * scale) {
            distinct.push(a.clone());
        }
    }
    distinct
}

/// The search of [`choose_gains`] over the family `Λ = ω, K_p = ω², K_d = 2ω` (the given gains kept): `ωT`
/// on a log grid from [`OMEGA_T_MAX`] down, [`OMEGA_STEPS`] values `ratio` apart.
struct Search<'a> {
    given: &'a GainOverrides,
    n: usize,
    kv: [f64; 4],
    p2: f64,
    lead: usize,
    velocity_weight: f64,
    a_list: &'a [DMatrix<f64>],
    period: f64,
    safety: Safety,
    ratio: f64,
}

impl Search<'_> {
    /// The gains at `ω` and their loop gains.
    fn gains_at(&self, omega: f64) -> Result<(Gains, LoopGains), CoreError> {
        let g = family(omega, self.given, self.n)?;
        let lg = loop_gains(&g, self.kv, self.p2, self.lead, self.velocity_weight);
        Ok((g, lg))
    }

    /// The grid's `s`-th `ω`, 1/s.
    fn grid_omega(&self, s: usize) -> f64 {
        OMEGA_T_MAX / self.ratio.powi(s as i32) / self.period
    }

    /// Feasible at `ω`: every posture keeps the safety factor. The cheap pole test first, and the test stops
    /// at the first posture that fails (most `ω` above the answer fail at the first one).
    fn feasible(&self, omega: f64, grid: usize) -> Result<bool, CoreError> {
        let (_, lg) = self.gains_at(omega)?;
        for a in self.a_list {
            if pole_radius(&(a * self.safety.gain_margin), self.period, &lg).is_none_or(|r| r >= 1.0) {
                return Ok(false);
            }
        }
        for a in self.a_list {
            if hand_contraction_exceeds(a, self.period, &lg, grid, self.safety.contraction)? {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The first grid index, from the top, that is feasible on the coarse grid.
    fn first_feasible(&self) -> Result<Option<usize>, CoreError> {
        for s in 0..OMEGA_STEPS {
            if self.feasible(self.grid_omega(s), SEARCH_GRID)? {
                return Ok(Some(s));
            }
        }
        Ok(None)
    }

    /// From the feasible grid index `s`: bisect (in log `ω`, [`REFINE_STEPS`] steps) towards the infeasible
    /// one above it, then confirm on the full grid, stepping down by `ratio` where the coarse grid missed a
    /// narrow peak. The `ω` and its confirmed margin (`None` when none was confirmed).
    fn refine(&self, s: usize) -> Result<(f64, Option<SampleRateMargin>), CoreError> {
        let mut lo = self.grid_omega(s);
        if s > 0 {
            let mut hi = self.grid_omega(s - 1);
            for _ in 0..REFINE_STEPS {
                let mid = (lo * hi).sqrt();
                if self.feasible(mid, SEARCH_GRID)? { lo = mid } else { hi = mid }
            }
        }
        for _ in 0..REFINE_STEPS {
            let (_, lg) = self.gains_at(lo)?;
            if let Some(m) = confirmed_margin(self.a_list, self.period, &lg, self.safety)? {
                return Ok((lo, Some(m)));
            }
            lo /= self.ratio;
        }
        Ok((lo, None))
    }

    /// Where nothing keeps the safety factor: the least bad `ω` among those with a stable feedback (a
    /// posture whose contraction is already above the least bad so far ends that `ω`'s sweep); the grid's
    /// smallest when none is stable.
    fn least_bad(&self) -> Result<f64, CoreError> {
        let mut least_bad: Option<(f64, f64)> = None;
        for s in 0..OMEGA_STEPS {
            let omega = self.grid_omega(s);
            let (_, lg) = self.gains_at(omega)?;
            let beat = least_bad.map_or(f64::INFINITY, |(c, _)| c);
            if let Some(c) = least_bad_candidate(self.a_list, self.period, &lg, FALLBACK_GRID, beat)?
                && c < beat
            {
                least_bad = Some((c, omega));
            }
        }
        Ok(least_bad.map_or(OMEGA_T_MIN / self.period, |(_, o)| o))
    }
}

/// The largest feedback bandwidth `ω ≤ omega_max` (1/s) at which the PD loop `K_p = ω²`, `K_d = 2ω` (in
/// acceleration units) on the loop matrices `a_list` (`A_p = T G(q_p) S`, `S` the gain's scaling into
/// torque) stays stable with the gain margin `gain_margin` at every posture: the sample-rate limit of the
/// feedback baselines (PD, PD-type ILC, computed torque, the RBF's `K_v r`). Steps down by the search grid's
/// ratio from `omega_max`, at most [`OMEGA_STEPS`] times; the smallest grid value if none is stable.
///
/// ```
/// use ilnn_core::analysis::auto_gains::feedback_bandwidth;
/// use ilnn_core::nalgebra::DMatrix;
/// let t = 0.01;
/// // An exact model (computed torque: A = T): the requested bandwidth is kept when it is stable...
/// assert_eq!(feedback_bandwidth(&[DMatrix::from_element(1, 1, t)], t, 0.5, 5.0, 2.0), 5.0);
/// // ...and lowered when it is not.
/// let w = feedback_bandwidth(&[DMatrix::from_element(1, 1, t)], t, 0.5, 500.0, 2.0);
/// assert!(w < 500.0 && w * t < 1.0);
/// ```
pub fn feedback_bandwidth(
    a_list: &[DMatrix<f64>],
    period: f64,
    velocity_weight: f64,
    omega_max: f64,
    gain_margin: f64,
) -> f64 {
    let ratio = (OMEGA_T_MAX / OMEGA_T_MIN).powf(1.0 / (OMEGA_STEPS - 1) as f64);
    let stable = |omega: f64| {
        a_list.iter().all(|a| {
            let n = a.nrows();
            let lg = LoopGains {
                lambda: vec![0.0; n],
                kp: vec![omega * omega; n],
                kd: vec![2.0 * omega; n],
                current: vec![0.0; n],
                learning: vec![0.0; n],
                lead: 1,
                velocity_weight,
            };
            pole_radius(&(a * gain_margin), period, &lg).is_some_and(|r| r < 1.0)
        })
    };
    let mut omega = omega_max;
    for _ in 0..OMEGA_STEPS {
        if stable(omega) {
            return omega;
        }
        omega /= ratio;
    }
    OMEGA_T_MIN / period
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{IlnnConfig, ReferenceSpec};

    fn reference(period: f64) -> Reference {
        let spec = ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0, 0.0], goal: vec![1.0, -0.5] };
        spec.build(period, std::path::Path::new(".")).unwrap()
    }

    #[test]
    fn the_chosen_bandwidth_sits_at_the_edge_of_the_safety_factor() {
        let t = 2e-3;
        let s = IlnnConfig::default().validate(2, 2).unwrap();
        let a = DMatrix::from_diagonal(&nalgebra::dvector![t, 3.0 * t]);
        let c = choose_gains(
            &s,
            &GainOverrides::default(),
            &reference(t),
            std::slice::from_ref(&a),
            t,
            0.5,
            Safety::default(),
        )
        .unwrap()
        .unwrap();
        assert!(c.within_safety, "{c:?}");
        // Independently: the family 5 % above the chosen ω breaks the safety factor; at ω it holds.
        let check = |omega: f64| {
            let g = family(omega, &GainOverrides::default(), 2).unwrap();
            let lg = loop_gains(&g, [1.0; 4], 1.0, 1, 0.5);
            let m = crate::analysis::margin::sample_rate_margin(&a, t, &lg).unwrap();
            let scaled = pole_radius(&(&a * 2.0), t, &lg).unwrap();
            m.contraction <= 0.9 && scaled < 1.0
        };
        assert!(check(c.omega));
        assert!(!check(c.omega * 1.05));
        assert_eq!(c.gains.gamma[0], LEARNING_PER_OMEGA * c.omega);
        assert_eq!(c.gains.kp[1], c.omega * c.omega);
        assert_eq!(c.chosen.len(), 5);
    }

    #[test]
    fn a_stronger_input_gives_a_smaller_bandwidth_and_given_gains_are_kept() {
        let t = 1e-3;
        let s = IlnnConfig::default().validate(1, 1).unwrap();
        let r = reference(t);
        let r1 = Reference {
            tracked: 1,
            q: r.q.iter().step_by(2).copied().collect(),
            qd: r.qd.iter().step_by(2).copied().collect(),
            ..r
        };
        let at = |g: f64, given: &GainOverrides| {
            choose_gains(&s, given, &r1, &[DMatrix::from_element(1, 1, g * t)], t, 0.5, Safety::default())
                .unwrap()
                .unwrap()
        };
        let (one, five) = (at(1.0, &GainOverrides::default()), at(5.0, &GainOverrides::default()));
        assert!(five.omega < one.omega / 3.0, "{} vs {}", five.omega, one.omega);
        let given = GainOverrides { kp: Some(vec![100.0]), ..Default::default() };
        let c = at(1.0, &given);
        assert_eq!(c.gains.kp, vec![100.0]);
        assert!(!c.chosen.contains(&"controller.formulation.kp".to_string()));
        let all = GainOverrides {
            lambda: Some(vec![1.0]),
            kp: Some(vec![1.0]),
            kd: Some(vec![1.0]),
            gamma: Some(vec![1.0]),
            gamma_f: Some(vec![1.0]),
        };
        let none = choose_gains(&s, &all, &r1, &[DMatrix::from_element(1, 1, t)], t, 0.5, Safety::default()).unwrap();
        assert!(none.is_none());
    }

    #[test]
    fn no_feasible_bandwidth_is_reported_not_hidden() {
        // An input matrix with opposite signs (a nominal of the wrong sign on one joint) cannot be made to
        // contract by any positive gain.
        let t = 1e-3;
        let s = IlnnConfig::default().validate(2, 2).unwrap();
        let a = DMatrix::from_diagonal(&nalgebra::dvector![t, -t]);
        let c = choose_gains(&s, &GainOverrides::default(), &reference(t), &[a], t, 0.5, Safety::default())
            .unwrap()
            .unwrap();
        assert!(!c.within_safety);
    }
}
