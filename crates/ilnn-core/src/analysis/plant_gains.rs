//! Gains chosen on the plant's own loop model, where it parts from the hand model.
//!
//! [`crate::analysis::auto_gains::choose_gains`] takes the largest `ω` of the family `Λ = ω, K_p = ω², K_d = 2ω,
//! Γ = Γ_f = 2.5ω` that keeps the hand model's margin; on an arm whose loop the hand model does not describe
//! (joint damping comparable to `M/T`: dm_control's reacher and manipulator) that `ω` leaves the loop barely
//! contracting. [`choose_gains_on_plant`] chooses `ω` (the feedback `K_p = ω²`, `K_d = 2ω`), the position weight
//! `ρ = Λ/ω` and the learning ratio `r = Γ/ω` on the plant's own loop model
//! ([`SampledLoop::from_linearisation`]) instead. `Λ` is freed from `ω` because on a joint whose own damping
//! `b/M` outweighs the feedback bandwidth, the learning needs a large weight of the position error in
//! `ẽ = e_v + Λ e_q` while a large `ω` breaks the feedback's margin (the reacher: trial 25 with `Λ = ω`,
//! trial 5 with `ρ` free):
//!
//! - the aim is the smallest contraction over the motion's own frequencies, `0 < θ ≤ H · 2π/N`
//!   ([`Reference::motion_band`]; [`loop_band_contraction`]). That band is what sets how fast a run's
//!   error falls: over twelve runs of the reacher and the manipulator its contraction ranks the measured
//!   ones, where the supremum over all frequencies (near Nyquist, where the error has little) does not;
//! - within robustness margins: the feedback within a trial stays stable with every feedback gain
//!   multiplied by [`Safety::gain_margin`], and the learning still contracts at every frequency (`< 1`), also
//!   with the learning gains multiplied by [`LEARNING_MARGIN`] (the contraction rises steeply past an edge in
//!   `r`: on the manipulator at `ω = 135`, `r = 4` learns from trial 8 and `r = 5` diverges);
//! - over the grid [`LAMBDA_RATIOS`] × [`RATIOS`] × [`PLANT_OMEGA_STEPS`] geometric values of `ωT` from [`OMEGA_T_MAX`] down to
//!   [`PLANT_OMEGA_T_MIN`] on a coarse frequency grid, then [`REFINE`] local steps and the full grid for the
//!   reported margin: a fixed number of margin evaluations, each bounded.

use crate::analysis::auto_gains::{
    GainChoice, GainOverrides, LEARNING_PER_OMEGA, OMEGA_T_MAX, Safety, family_with, loop_gains,
};
use crate::analysis::margin::{
    GRID, LoopGains, SampleRateMargin, SampledLoop, loop_band_contraction, loop_contraction_reaches, loop_margin,
    loop_pole_radius,
};
use crate::error::CoreError;
use crate::ilnn::IlnnSettings;
use crate::ilnn::gains::Gains;
use crate::problem::reference::Reference;

/// The learning ratios `r = Γ/ω` scanned.
pub const RATIOS: [f64; 7] = [0.5, 0.75, 1.0, 1.5, 2.5, 3.2, 5.0];
/// The ratios `Λ/ω` scanned: the weight of the position error in the learning error `e_v + Λ e_q`, beside
/// the feedback `K_p = ω²`, `K_d = 2ω` (never below 1).
pub const LAMBDA_RATIOS: [f64; 7] = [1.0, 1.6, 2.5, 4.0, 6.3, 10.0, 16.0];
/// Points of the geometric `ωT` grid scanned per pair of ratios.
pub const PLANT_OMEGA_STEPS: usize = 16;
/// Smallest `ωT` scanned.
pub const PLANT_OMEGA_T_MIN: f64 = 1e-3;
/// Factor on the learning gains at which the learning must still contract.
pub const LEARNING_MARGIN: f64 = 1.25;
/// Frequencies of the coarse grid of the scan.
pub const PLANT_SEARCH_GRID: usize = 128;
/// Steps of the local refinement around the best grid point (each tries four neighbours).
pub const REFINE: usize = 6;
/// Frequencies of the motion's band.
pub const BAND_POINTS: usize = 32;

/// One point of the search: the feedback bandwidth `ω` (1/s), `Γ/ω` and `Λ/ω`.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    omega: f64,
    ratio: f64,
    lambda_ratio: f64,
}

/// The gains not given in `given` that minimise the contraction over the motion's band on `loops` (one per
/// posture, [`IlnnSettings::sampled_loop`]) within the robustness margins (module documentation), for the
/// sample period `period`. `Ok(None)` when the margin does not apply, every gain was given, or no candidate
/// keeps the margins (the caller keeps the hand model's choice). [`GainChoice::margin`] is the supremum over
/// every frequency, as the run reports it.
pub fn choose_gains_on_plant(
    settings: &IlnnSettings,
    given: &GainOverrides,
    reference: &Reference,
    loops: &[SampledLoop],
    period: f64,
    safety: Safety,
) -> Result<Option<GainChoice>, CoreError> {
    if !settings.margin_applies() || given.all_given() || loops.is_empty() {
        return Ok(None);
    }
    let search = Search {
        settings,
        given,
        loops,
        safety,
        kv: settings.kernel_values(),
        p2: settings.basis_norm2(reference)?,
        band: reference.motion_band(),
    };
    let step = (OMEGA_T_MAX / PLANT_OMEGA_T_MIN).powf(1.0 / (PLANT_OMEGA_STEPS - 1) as f64);
    let Some(best) = search.scan(period, step)? else { return Ok(None) };
    let at = search.refine(best, step)?;
    let (g, lg) = search.gains_at(at)?;
    let mut margin: Option<SampleRateMargin> = None;
    for l in loops {
        let m = loop_margin(l, &lg, GRID)?;
        if margin.is_none_or(|w| m.contraction > w.contraction) {
            margin = Some(m);
        }
    }
    // Every candidate keeps the robustness margins; the contraction is the aim, not a bound (the
    // manipulator's best is 0.97 over all frequencies), so the choice is within its safety.
    let margin = margin.expect("at least one loop");
    Ok(Some(GainChoice::of(at.omega, g, given, margin, loops.len(), true, safety)))
}

/// What the search scores candidates against.
struct Search<'a> {
    settings: &'a IlnnSettings,
    given: &'a GainOverrides,
    loops: &'a [SampledLoop],
    safety: Safety,
    /// The kernels' values `(F(0), F(1), F_f(0), F_f(1))`.
    kv: [f64; 4],
    /// `‖φ‖²`.
    p2: f64,
    /// The motion's band `θ_max`, rad per sample.
    band: f64,
}

impl Search<'_> {
    /// The gain vectors and loop gains of candidate `c`, the given ones kept.
    fn gains_at(&self, c: Candidate) -> Result<(Gains, LoopGains), CoreError> {
        let g = family_with(c.omega, c.ratio, c.lambda_ratio, self.given, self.settings.n)?;
        let lg = loop_gains(&g, self.kv, self.p2, self.settings.config.lead, 0.5);
        Ok((g, lg))
    }

    /// The worst contraction over the motion's band, or None outside the robustness margins or when it is
    /// not below `beat` (the cheap band is computed before the margins over every frequency, so a candidate
    /// that cannot win costs little).
    fn score(&self, c: Candidate, beat: f64) -> Result<Option<f64>, CoreError> {
        let (_, lg) = self.gains_at(c)?;
        let gm = self.safety.gain_margin;
        if self.loops.iter().any(|l| loop_pole_radius(l, &lg, gm).is_none_or(|r| r >= 1.0)) {
            return Ok(None);
        }
        let mut worst: f64 = 0.0;
        for l in self.loops {
            let in_band = loop_band_contraction(l, &lg, self.band, BAND_POINTS)
                .ok_or_else(|| CoreError::Dimension("the margin of these gains is not finite".into()))?;
            worst = worst.max(in_band);
        }
        if worst >= beat {
            return Ok(None);
        }
        let mut hot = lg.clone();
        hot.current.iter_mut().chain(hot.learning.iter_mut()).for_each(|v| *v *= LEARNING_MARGIN);
        for l in self.loops {
            let contracts = |g: &LoopGains| loop_contraction_reaches(l, g, PLANT_SEARCH_GRID, 1.0).map(|r| !r);
            if !(contracts(&hot)? && contracts(&lg)?) {
                return Ok(None);
            }
        }
        Ok(Some(worst))
    }

    /// The best point of the grid `Λ/ω × Γ/ω × ωT` (geometric in `ωT`, by factors `step`), with its score.
    fn scan(&self, period: f64, step: f64) -> Result<Option<(f64, Candidate)>, CoreError> {
        // A ratio does not matter when the gains it sets are given.
        let given = self.given;
        let ratios: &[f64] =
            if given.gamma.is_some() && given.gamma_f.is_some() { &[LEARNING_PER_OMEGA] } else { &RATIOS };
        let lambda_ratios: &[f64] = if given.lambda.is_some() { &[1.0] } else { &LAMBDA_RATIOS };
        let mut best: Option<(f64, Candidate)> = None;
        for &lambda_ratio in lambda_ratios {
            for &ratio in ratios {
                for s in 0..PLANT_OMEGA_STEPS {
                    let c = Candidate { omega: OMEGA_T_MAX / step.powi(s as i32) / period, ratio, lambda_ratio };
                    if let Some(v) = self.score(c, best.map_or(f64::INFINITY, |b| b.0))? {
                        best = Some((v, c));
                    }
                }
            }
        }
        Ok(best)
    }

    /// [`REFINE`] steps from `(value, at)`: each tries each parameter a sub-step either way, the sub-steps
    /// halving (in log) every step.
    fn refine(&self, (mut value, mut at): (f64, Candidate), step: f64) -> Result<Candidate, CoreError> {
        let (mut dw, mut dr) = (step.sqrt(), 1.1f64);
        for _ in 0..REFINE {
            let Candidate { omega, ratio, lambda_ratio } = at;
            for c in [
                Candidate { omega: omega * dw, ..at },
                Candidate { omega: omega / dw, ..at },
                Candidate { ratio: ratio * dr, ..at },
                Candidate { ratio: ratio / dr, ..at },
                Candidate { lambda_ratio: lambda_ratio * dr, ..at },
                Candidate { lambda_ratio: (lambda_ratio / dr).max(1.0), ..at },
            ] {
                if let Some(v) = self.score(c, value)? {
                    (value, at) = (v, c);
                }
            }
            (dw, dr) = (dw.sqrt(), dr.sqrt());
        }
        Ok(at)
    }
}

/// The contraction of the plant's loop `lp` over the motion's band (`0 < θ ≤ H · 2π/N`, [`Reference::motion_band`]) with `gains`: what
/// [`choose_gains_on_plant`] minimises, for comparing a choice with the hand model's.
pub fn band_contraction(lp: &SampledLoop, gains: &LoopGains, reference: &Reference) -> Option<f64> {
    loop_band_contraction(lp, gains, reference.motion_band(), BAND_POINTS)
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use nalgebra::DMatrix;

    use super::*;
    use crate::{IlnnConfig, NominalG, ReferenceSpec};

    #[test]
    fn on_a_damped_joint_the_plant_choice_contracts_faster_over_the_motion_within_its_margins() {
        // One joint, M = 1e-4 kg·m², damping b = 0.01 N·m·s/rad at T = 20 ms (bT/M = 2), implicit damping:
        // v(k+1) = (M v + T u)/(M + T b). An exact nominal Ĝ = 1/M.
        let (t, m, b) = (0.02, 1e-4, 0.01);
        let mut cfg = IlnnConfig { nominal: NominalG::Matrix { rows: vec![vec![1.0 / m]] }, ..IlnnConfig::default() };
        if let Some(band) = cfg.validate(1, 1).unwrap().band_around_nominal() {
            cfg.sv_band = band;
        }
        let settings = cfg.validate(1, 1).unwrap();
        let reference = ReferenceSpec::RestToRest { duration: 3.0, start: vec![0.0], goal: vec![1.0] }
            .build(t, Path::new("."))
            .unwrap();
        let s = m / (m + t * b);
        let f = DMatrix::from_row_slice(2, 2, &[1.0, t * s, 0.0, s]);
        let bu = DMatrix::from_row_slice(2, 1, &[t * t / (m + t * b), t / (m + t * b)]);
        let lp = settings.sampled_loop(f, &bu).unwrap();
        let given = GainOverrides::default();
        let c = choose_gains_on_plant(&settings, &given, &reference, std::slice::from_ref(&lp), t, Safety::default())
            .unwrap()
            .expect("a choice");
        let (kv, p2, lead) =
            (settings.kernel_values(), settings.basis_norm2(&reference).unwrap(), settings.config.lead);
        let chosen = loop_gains(&c.gains, kv, p2, lead, 0.5);
        // The margins hold, checked again here.
        assert!(loop_pole_radius(&lp, &chosen, Safety::default().gain_margin).unwrap() < 1.0);
        assert!(loop_margin(&lp, &chosen, GRID).unwrap().contraction < 1.0);
        assert!((loop_margin(&lp, &chosen, GRID).unwrap().contraction - c.margin.contraction).abs() < 1e-12);
        // Faster over the motion's band than the hand model's family at its undamped choice ωT = 0.135.
        let hand = family_with(0.135 / t, LEARNING_PER_OMEGA, 1.0, &given, 1).unwrap();
        let hand = loop_gains(&hand, kv, p2, lead, 0.5);
        let (now, then) =
            (band_contraction(&lp, &hand, &reference).unwrap(), band_contraction(&lp, &chosen, &reference).unwrap());
        assert!(then < now, "band contraction {then} chosen vs {now} hand");
    }
}
