//! The ILNN's loop on the plant's own model: its one-period linearisation at postures along the reference
//! ([`ilnn_core::analysis::linearise`]), the gains chosen again on it where the hand model's are too slow
//! ([`ilnn_core::analysis::plant_gains`]), and the figures a run reports from it (margins, predicted contraction, the
//! loop model for the modelled trials). docs/algorithm.md, "The plant's own loop model".

use ilnn_core::analysis::linearise::linearise_period;
use ilnn_core::analysis::plant_gains::{band_contraction, choose_gains_on_plant};
use ilnn_core::nalgebra::DMatrix;
use ilnn_core::{IlnnSettings, Safety};

use crate::config::loaded::LoadedExperiment;
use crate::error::Result;
use crate::plant::task_path::PathCheck;
use crate::setup::experiment_setup::{RunLoopModel, Setup, in_file};
use crate::setup::model_nominal::{NominalSource, nominal_at, tracked_rows};
use crate::setup::report::{IlnnReport, SlowerAboveBand};

/// The figures of the loop as run, into `report`: of the plant's own loops `plant_loops` (at
/// [`plant_loops`]' [`LOOP_POSTURES`]; the modelled trials through `model_loops`, at [`MODEL_POSTURES`])
/// where it could be linearised (with their margins `plant_margins`, one per loop, when already computed),
/// else of the hand model's at the true input matrix `g_true`. The margin is the start posture's (what the
/// warning and the refusal of given gains use, docs/algorithm.md); the predicted contraction the slowest
/// posture's over the motion's band; the modelled trials step through every posture of `model_loops`.
pub(crate) fn loop_figures(
    le: &LoadedExperiment,
    setup: &Setup,
    settings: &IlnnSettings,
    (plant_loops, model_loops): (Vec<ilnn_core::SampledLoop>, Vec<ilnn_core::SampledLoop>),
    plant_margins: Vec<ilnn_core::SampleRateMargin>,
    g_true: &[Vec<f64>],
    report: &mut IlnnReport,
) -> Result<()> {
    let period = setup.plant.sample_period();
    let vw = setup.plant.velocity_weight();
    let gains = settings.loop_gains(&setup.reference).map_err(|e| in_file(le, e))?;
    let on_plant = !plant_loops.is_empty();
    let (loops, margin) = match (plant_loops.is_empty(), &gains) {
        (false, Some(g)) => {
            let margins = if plant_margins.len() == plant_loops.len() {
                plant_margins
            } else {
                let margin =
                    |lp| ilnn_core::loop_margin(lp, g, ilnn_core::analysis::margin::GRID).map_err(|e| in_file(le, e));
                plant_loops.iter().map(margin).collect::<Result<Vec<_>>>()?
            };
            if margins.len() > 1 {
                report.margin_along_path =
                    margins.iter().copied().reduce(|a, b| if b.contraction > a.contraction { b } else { a });
            }
            (plant_loops, margins.first().copied())
        }
        _ => (
            settings
                .loop_input(g_true, period)
                .map(|a| ilnn_core::SampledLoop::double_integrator(&a, period, vw))
                .into_iter()
                .collect(),
            settings.sample_rate_margin_with(&setup.reference, g_true, period, vw).map_err(|e| in_file(le, e))?,
        ),
    };
    report.margin = margin;
    if let (false, Some(g)) = (loops.is_empty(), &gains) {
        report.predicted_contraction = slowest_band(&loops, g, &setup.reference);
        report.slower_above_band = slower_above_band(&loops, g, &setup.reference, report);
        // The modelled trials in task space only on the plant's reduced loop ([`crate::setup::task_loop`]).
        if le.exp.task.is_none() || on_plant {
            // `model_loops` is linearised only where `plant_loops` was (the plant's own loop).
            let loops = if model_loops.is_empty() { loops } else { model_loops };
            report.loop_model = Some(RunLoopModel { loops, gains: g.clone(), deadzone: settings.deadzone().to_vec() });
        }
    }
    Ok(())
}

/// The slowest contraction over the motion's band among `loops` with `gains`
/// ([`ilnn_core::analysis::plant_gains::band_contraction`]); `None` when one is not finite.
fn slowest_band(
    loops: &[ilnn_core::SampledLoop],
    gains: &ilnn_core::LoopGains,
    r: &ilnn_core::Reference,
) -> Option<f64> {
    loops.iter().try_fold(0.0f64, |worst, lp| band_contraction(lp, gains, r).map(|b| worst.max(b)))
}

/// The contraction per trial above which [`SlowerAboveBand`] names where the loop learns slowly: an error
/// component there loses less than half of itself a trial.
pub const SLOW_CONTRACTION: f64 = 0.5;

/// Where, above the motion's band, the loop `loops` with `gains` contracts more slowly than
/// [`SLOW_CONTRACTION`] (the lowest such frequency over the postures,
/// [`ilnn_core::analysis::margin::loop_slower_from`]), when its slowest contraction over every frequency
/// (`report`'s margins) is above both that and twice the predicted one: the arms whose later trials fall more
/// slowly than the band figure says, as the error left moves up out of the band (docs/own-arm.md, "What the
/// predicted contraction covers").
fn slower_above_band(
    loops: &[ilnn_core::SampledLoop],
    gains: &ilnn_core::LoopGains,
    r: &ilnn_core::Reference,
    report: &IlnnReport,
) -> Option<SlowerAboveBand> {
    let band = report.predicted_contraction?;
    let slowest = [report.margin, report.margin_along_path].iter().flatten().map(|m| m.contraction).fold(0.0, f64::max);
    if slowest <= SLOW_CONTRACTION.max(2.0 * band) {
        return None;
    }
    let from = loops
        .iter()
        .filter_map(|lp| {
            ilnn_core::analysis::margin::loop_slower_from(lp, gains, r.motion_band(), SLOW_CONTRACTION, SLOW_POINTS)
        })
        .fold(f64::INFINITY, f64::min);
    from.is_finite().then(|| SlowerAboveBand::new(from, slowest, r))
}

/// Frequencies [`slower_above_band`] tries between the motion's band and Nyquist.
const SLOW_POINTS: usize = 512;

/// Most MuJoCo steps the plant's loop model may take (a central difference per state and input component).
pub const LINEARISE_STEPS: usize = 200_000;

/// Postures along the reference at which the plant's own loop is linearised for its margins, the gains chosen
/// on it and the predicted contraction: evenly spaced samples `p · N / (LOOP_POSTURES − 1)`, the first the
/// initial posture.
pub const LOOP_POSTURES: usize = 4;

/// Postures the modelled trials step through ([`RunLoopModel`], the same spacing; fewer where
/// [`LINEARISE_STEPS`] or the trial's samples allow fewer). The loop changes along a trial: on the kitchen
/// Franka (joint damping 100 N·m·s/rad) the modelled contraction over the run's pairs of trials is 0.55 through
/// 4 postures, 0.50 through 16 and 0.40 through the 23 its 1000 samples allow, beside 0.40 measured.
pub const MODEL_POSTURES: usize = 32;

/// The plant's own loops for joint-space tracking: its sampled model `(F, B)` of one control period
/// ([`ilnn_core::analysis::linearise::linearise_period`], with zero input) at `wanted` postures along the
/// reference ([`LOOP_POSTURES`] for the figures, [`MODEL_POSTURES`] for the modelled trials; the first the
/// initial state's, where the nominal is taken), each moving at the reference's peak velocity, closed through
/// the nominal the networks there start from (`along` = `nominal.along_path`'s `(diagonal, scale)`: the model
/// at that posture; else the one nominal). In task space the loop reduced to
/// the tracked coordinates at the start and the IK's postures along `path` (`extra` the nominal's period
/// inertia; [`crate::setup::task_loop`]). Empty where the plant cannot be linearised at the start (the hand
/// model's margin stands); a later posture that cannot be linearised ends the list there. Moving, joint
/// friction slides (a constant force, which linearises away); at rest it would stick and hide the input (the
/// Jaco's `frictionloss`: 0.96 predicted at rest, 0.18 measured).
pub(crate) fn plant_loops(
    le: &LoadedExperiment,
    setup: &mut Setup,
    settings: &IlnnSettings,
    along: Option<&NominalSource>,
    (extra, path): (Option<&DMatrix<f64>>, Option<&PathCheck>),
    wanted: usize,
) -> Result<Vec<ilnn_core::SampledLoop>> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    let task = setup.layout.is_task_space();
    let fits = if task {
        setup.plant.dof() == m && setup.layout.state_dim() == 2 * (n + m)
    } else {
        setup.layout.state_dim() == 2 * n
    };
    if !fits || !settings.margin_applies() {
        return Ok(Vec::new());
    }
    // Bounded: each linearisation simulates 2(n_x + m) periods; all of them never more than one trial does,
    // nor more than LINEARISE_STEPS MuJoCo steps (so `validate` stays quick whatever the file's period).
    let periods = 2 * (setup.layout.state_dim() + m);
    let r = &setup.reference;
    let postures = wanted.min(r.intervals() / periods).min(LINEARISE_STEPS / (periods * setup.plant.substeps()).max(1));
    if task {
        // Only where the nominal takes the period's inertia (elsewhere the period adds nothing the hand model's
        // double integrator lacks, and the reduced loop leaves the null space out), and without dry friction: a
        // joint the lift moves slowly at the path's peak would stick in the linearisation and hide its input
        // (the Jaco, whose friction loss is what takes the period's inertia there).
        let friction = setup.plant.dry_friction().iter().any(|f| *f > 0.0);
        let Some(extra) = extra.filter(|_| !friction) else { return Ok(Vec::new()) };
        return Ok(crate::setup::task_loop::task_plant_loops(setup, settings, along, extra, path, postures));
    }
    let peak = r.peak_velocity().to_vec();
    let rows_n = tracked_rows(le, n);
    let mut loops = Vec::with_capacity(postures);
    for p in 0..postures {
        let mut x = setup.x0.clone();
        let at = (p * r.intervals()).checked_div(postures - 1).unwrap_or(0);
        if p > 0 {
            setup.layout.joint_positions_mut(&mut x).copy_from_slice(setup.reference.q_at(at));
        }
        setup.layout.joint_rates_mut(&mut x).copy_from_slice(&peak);
        // A posture that cannot be linearised leaves the start's loop alone (the postures stay evenly spaced).
        let Ok((f, b)) = linearise_period(setup.plant.as_mut(), &x, &vec![0.0; m]) else {
            loops.truncate(1);
            break;
        };
        let lp = match along {
            Some(source) if p > 0 => {
                let q = setup.reference.q_at(at).to_vec();
                let g0 = nominal_at(setup.plant.as_mut(), &q, source, rows_n).map_err(|e| in_file(le, e))?;
                settings.sampled_loop_with_nominal(f, &b, &g0)
            }
            _ => settings.sampled_loop(f, &b),
        };
        let Some(lp) = lp else {
            loops.truncate(1);
            break;
        };
        loops.push(lp);
    }
    Ok(loops)
}

/// How much slower (as a factor on the contraction) the plant's own loop model may find the hand model's
/// gains before they are chosen again on the plant's model.
pub const HAND_MODEL_AGREES: f64 = 1.25;

/// Where gains were chosen on the hand model and the plant's own loops `loops` (at [`plant_loops`]'
/// postures) find them more than [`HAND_MODEL_AGREES`] times slower at the slowest posture, choose them again
/// on the plant's model at every posture ([`ilnn_core::analysis::plant_gains::choose_gains_on_plant`]) and keep that
/// choice where it contracts faster over the motion's band at the slowest posture (replacing `chosen`). Where
/// the two models agree the hand model's choice stands (its fast path). The settings to run with, and their
/// margins at every posture when they were computed here (the gains kept; empty otherwise).
pub(crate) fn gains_on_the_plant(
    le: &LoadedExperiment,
    setup: &Setup,
    cfg: &mut ilnn_core::IlnnConfig,
    settings: IlnnSettings,
    loops: &[ilnn_core::SampledLoop],
    chosen: &mut Option<ilnn_core::GainChoice>,
) -> Result<(IlnnSettings, Vec<ilnn_core::SampleRateMargin>)> {
    let Some(hand) = chosen.as_ref() else { return Ok((settings, Vec::new())) };
    let err = |e| in_file(le, e);
    let reference = &setup.reference;
    let Some(hand_gains) = settings.loop_gains(reference).map_err(err)? else { return Ok((settings, Vec::new())) };
    let mut on_plant = Vec::with_capacity(loops.len());
    for lp in loops {
        on_plant.push(ilnn_core::loop_margin(lp, &hand_gains, ilnn_core::analysis::margin::GRID).map_err(err)?);
    }
    let slowest = on_plant.iter().map(|m| m.contraction).fold(0.0, f64::max);
    let kept = |settings| Ok((settings, on_plant.clone()));
    if slowest <= HAND_MODEL_AGREES * hand.margin.contraction {
        return kept(settings);
    }
    let period = setup.plant.sample_period();
    let Some(c) =
        choose_gains_on_plant(&settings, &le.given.gains, reference, loops, period, Safety::default()).map_err(err)?
    else {
        return kept(settings);
    };
    let mut tried = cfg.clone();
    c.gains.write_into(&mut tried);
    let tried_settings = tried.validate(settings.n, settings.m).map_err(err)?;
    let band = |g: Option<ilnn_core::LoopGains>| g.and_then(|g| slowest_band(loops, &g, reference));
    let (now, then) = (band(Some(hand_gains)), band(tried_settings.loop_gains(reference).map_err(err)?));
    match (now, then) {
        (Some(now), Some(then)) if then < now => {
            *cfg = tried;
            *chosen = Some(c);
            Ok((tried_settings, Vec::new()))
        }
        _ => kept(settings),
    }
}
