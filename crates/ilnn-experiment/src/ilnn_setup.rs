//! The ILNN's settings for an experiment's plant: the nominal from the model, the gains not given chosen
//! from the model and the sample period, the projection band, the checks against the margin; and its build.

use crate::experiment_plant::{ExperimentPlant, PlantQueryError};
use ilnn_core::linearise::linearise_period;
use ilnn_core::plant_gains::{band_contraction, choose_gains_on_plant};
use ilnn_core::{Formulation, GainOverrides, Gains, Ilnn, IlnnSettings, NominalG, NominalModel, Safety, choose_gains};

use crate::error::Result;
use crate::loaded::LoadedExperiment;
use crate::setup::{RunLoopModel, Setup, SetupReport, in_file};

/// Build the ILNN for the experiment: its settings as [`ilnn_settings`] derives them, and, for a nominal
/// along the path, each network's `Ĝ_0[k]` from the model; with what was derived.
pub fn build_ilnn(le: &LoadedExperiment, setup: &mut Setup) -> Result<(Ilnn, SetupReport)> {
    let IlnnDerived { settings, along, report } = ilnn_settings(le, setup)?;
    let mut ilnn = Ilnn::new(settings, &setup.reference).map_err(|e| in_file(le, e))?;
    if let Some((diagonal, scale)) = along
        && le.exp.task.is_none()
    {
        // Joint space: each network's Ĝ_0[k] from the model at the reference posture q_des(t_k).
        for k in 0..setup.reference.intervals() {
            let n = tracked_rows(le, setup.plant.tracked());
            let g = nominal_at(setup.plant.as_mut(), setup.reference.q_at(k), diagonal, scale, n)
                .map_err(|e| in_file(le, format!("sample {k} of the reference: {e}")))?;
            ilnn.set_nominal_at(k, &g);
        }
    } else if let Some((diagonal, scale)) = along {
        // Task space: the posture is known only once measured, at the first visit of each network.
        ilnn.set_nominal_model(Box::new(ModelNominal { plant: le.plant()?, layout: setup.layout, diagonal }), scale);
    }
    Ok((ilnn, report))
}

/// `scale · M(q)⁻¹` (or its diagonal form) at posture `q`, row-major, as `n` tracked rows: the literal
/// formulation tracks `[q; q̇]`, whose position rows of `G` are structural zeros above `M⁻¹`.
pub(crate) fn nominal_at(
    plant: &mut dyn ExperimentPlant,
    q: &[f64],
    diagonal: bool,
    scale: f64,
    n: usize,
) -> Result<Vec<f64>, PlantQueryError> {
    let rows = with_position_rows(plant.input_matrix(q, diagonal)?, n);
    Ok(rows.into_iter().flatten().map(|v| v * scale).collect())
}

/// Rows of `Ĝ` for `dof` tracked plant coordinates: `2·dof` in the literal formulation, `dof` in the composite.
fn tracked_rows(le: &LoadedExperiment, dof: usize) -> usize {
    if matches!(le.exp.controller.formulation, Formulation::Literal { .. }) { 2 * dof } else { dof }
}

/// Zero rows prepended up to `n` rows (the literal formulation's position rows).
fn with_position_rows(rows: Vec<Vec<f64>>, n: usize) -> Vec<Vec<f64>> {
    let m = rows.first().map_or(0, Vec::len);
    let zeros = n.saturating_sub(rows.len());
    std::iter::repeat_n(vec![0.0; m], zeros).chain(rows).collect()
}

/// Postures along the reference at which the automatic gains are checked (evenly spaced samples).
pub const GAIN_POSTURES: usize = 16;

/// The ILNN's settings for an experiment's plant, and what was derived for them.
pub struct IlnnDerived {
    /// The validated settings.
    pub settings: IlnnSettings,
    /// `(diagonal, scale)` when `nominal.along_path` asks for the model along the path.
    pub along: Option<(bool, f64)>,
    /// The margin, the predicted contraction, the loop model, the gains chosen and the projection band.
    pub report: SetupReport,
}

/// The ILNN's validated settings for the experiment's plant: a `model` nominal derived from it at the
/// initial posture, the gains the file does not give chosen from the model and the sample period, and the
/// figures of the loop as run (the sample-rate margin against the plant's true input matrix at the initial
/// posture, the predicted contraction, the loop model).
///
/// Given gains that break that margin (contraction above 1.05 or an unstable feedback) are refused with
/// the largest safe values, unless `le.allow_unstable`.
pub fn ilnn_settings(le: &LoadedExperiment, setup: &mut Setup) -> Result<IlnnDerived> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    let mut report = SetupReport::default();
    let q0 = setup.q0();
    let along = match le.exp.controller.nominal {
        NominalG::Model { along_path: true, diagonal, scale } => Some((diagonal, scale)),
        _ => None,
    };
    if setup.layout.is_task_space() {
        report.task_path =
            crate::task_path::check_path(setup.plant.as_mut(), setup.layout, &setup.reference, &setup.x0).ok();
    }
    let (mut cfg, template) = resolved_config(le, setup, &q0)?;
    if template.margin_applies() && !le.given.gains.all_given() {
        report.gains = hand_model_gains(le, setup, &template, &q0, along, report.task_path.as_ref())?;
        if let Some(c) = &report.gains {
            c.gains.write_into(&mut cfg);
        }
    }
    report.sv_band = (!le.given.sv_band).then_some(cfg.sv_band);
    let mut settings = cfg.validate(n, m).map_err(|e| in_file(le, e))?;
    // The plant's own loop at postures along the reference (its `Ĝ_0⁺` does not depend on the gains, so it
    // serves every gain choice), and its margin once the gains are final.
    let plant_loops = plant_loops(le, setup, &settings, along)?;
    let mut plant_margin = None;
    if !plant_loops.is_empty() {
        (settings, plant_margin) = gains_on_the_plant(le, setup, &mut cfg, settings, &plant_loops, &mut report.gains)?;
    }
    if let Some(ns) = default_null_space(setup, &cfg, &q0) {
        cfg.null_space = Some(ns.clone());
        report.null_space = Some(ns);
        settings = cfg.validate(n, m).map_err(|e| in_file(le, e))?;
    }
    settings.check_against(&setup.reference, setup.plant.state_dim()).map_err(|e| in_file(le, e))?;
    check_segmental_precision(le, &settings)?;
    let g_true = setup.plant.input_matrix(&q0, false).map_err(|e| in_file(le, e))?;
    loop_figures(le, setup, &settings, plant_loops, plant_margin, &g_true, &mut report)?;
    if let Some(margin) = report.margin
        && margin.verdict().is_some()
        && !le.allow_unstable
        && le.given.gains.any_given()
    {
        let period = (setup.plant.sample_period(), setup.plant.velocity_weight());
        return Err(in_file(le, refusal(&settings, &le.given.gains, &setup.reference, &g_true, period, &margin)));
    }
    Ok(IlnnDerived { settings, along, report })
}

/// The file's `[controller]` with a `model` nominal taken from the plant at `q0` and, when the file gives
/// none, the projection band set around it; and its settings validated with the gains as they stand (`Ĝ_0`
/// does not depend on the gains, so they give `A_p` for the gain search).
fn resolved_config(
    le: &LoadedExperiment,
    setup: &mut Setup,
    q0: &[f64],
) -> Result<(ilnn_core::IlnnConfig, IlnnSettings)> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    let mut cfg = le.exp.controller.clone();
    if let NominalG::Model { diagonal, .. } = cfg.nominal {
        let rows = setup.plant.input_matrix(q0, diagonal).map_err(|e| in_file(le, e))?;
        let rows_n = tracked_rows(le, n);
        cfg.resolve_nominal(|_| with_position_rows(rows, rows_n));
    }
    let mut template = cfg.validate(n, m).map_err(|e| in_file(le, e))?;
    if !le.given.sv_band
        && let Some(band) = template.band_around_nominal()
    {
        cfg.sv_band = band;
        template = cfg.validate(n, m).map_err(|e| in_file(le, e))?;
    }
    Ok((cfg, template))
}

/// The gains the file does not give, chosen on the hand model of the loop ([`choose_gains`]) at the initial
/// posture `q0` and at [`GAIN_POSTURES`] postures along the reference: its own in joint space, in task space
/// the damped least-squares IK's of the reference (`path`, [`crate::task_path`]) where it was solved. With
/// `nominal.along_path` (`along`) each posture's loop has the nominal taken there.
fn hand_model_gains(
    le: &LoadedExperiment,
    setup: &mut Setup,
    template: &IlnnSettings,
    q0: &[f64],
    along: Option<(bool, f64)>,
    path: Option<&crate::task_path::PathCheck>,
) -> Result<Option<ilnn_core::GainChoice>> {
    let period = setup.plant.sample_period();
    let vw = setup.plant.velocity_weight();
    let rows_n = tracked_rows(le, setup.plant.tracked());
    let mut postures: Vec<Vec<f64>> = vec![q0.to_vec()];
    if le.exp.task.is_none() {
        let r = &setup.reference;
        let last = r.intervals();
        for p in 1..GAIN_POSTURES {
            postures.push(r.q_at(p * last / (GAIN_POSTURES - 1)).to_vec());
        }
    } else if let Some(path) = path.filter(|p| p.postures.len() > 1) {
        let last = path.postures.len() - 1;
        for p in 1..GAIN_POSTURES {
            postures.push(path.postures[p * last / (GAIN_POSTURES - 1)].1.clone());
        }
    }
    let mut a_list = Vec::new();
    for q in &postures {
        let g = setup.plant.input_matrix(q, false).map_err(|e| in_file(le, e))?;
        let a = match along {
            Some((diagonal, scale)) => {
                let g0 = nominal_at(setup.plant.as_mut(), q, diagonal, scale, rows_n).map_err(|e| in_file(le, e))?;
                template.loop_input_with(&g, &g0, period)
            }
            None => template.loop_input(&g, period),
        };
        a_list.extend(a);
    }
    choose_gains(template, &le.given.gains, &setup.reference, &a_list, period, vw, Safety::default())
        .map_err(|e| in_file(le, e))
}

/// How far below the task's feedback bandwidth `ω` the default null-space posture term acts:
/// `ω_ns = ω / NULL_SPACE_SEPARATION`, a decade (so it settles the redundant joints on a slower time scale
/// than the task's feedback, which it would otherwise fight through the inexact projection, and stays far
/// inside the sample-rate bound `ωT`).
pub const NULL_SPACE_SEPARATION: f64 = 10.0;

/// The null-space posture term for a task with more joints `m` than tracked coordinates `n`, when the file
/// gives none (`controller.null_space`): at the rest posture `q_0` (the initial one),
///
/// ```text
/// K_p = ω_ns² diag M(q_0),   K_d = 2 ω_ns diag M(q_0),   ω_ns = √(min K_p of the task) / NULL_SPACE_SEPARATION
/// ```
///
/// (N·m/rad and N·m·s/rad per joint): each joint's posture loop at `ω_ns` whatever its inertia, as the
/// joint-space feedback `M (ω² e + 2ω ė)` is. Without it nothing opposes gravity in the null space of `Ĝ` and
/// a redundant arm folds in trial 0 (docs/task-space.md). `None` in joint space, for `m ≤ n`, outside the
/// composite formulation, or when the plant gives no usable mass matrix.
fn default_null_space(
    setup: &mut Setup,
    cfg: &ilnn_core::IlnnConfig,
    q0: &[f64],
) -> Option<ilnn_core::NullSpaceConfig> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    if !setup.layout.is_task_space() || m <= n || cfg.null_space.is_some() || setup.plant.dof() != m {
        return None;
    }
    let Formulation::Composite { kp, .. } = &cfg.formulation else { return None };
    let omega = kp.iter().copied().fold(f64::INFINITY, f64::min).sqrt() / NULL_SPACE_SEPARATION;
    let mut mass = vec![0.0; m * m];
    setup.plant.mass_matrix(q0, &mut mass);
    let diag: Vec<f64> = (0..m).map(|j| mass[j * m + j]).collect();
    if !omega.is_finite() || omega <= 0.0 || diag.iter().any(|d| !d.is_finite() || *d <= 0.0) {
        return None;
    }
    Some(ilnn_core::NullSpaceConfig {
        posture: Vec::new(),
        kp: diag.iter().map(|d| omega * omega * d).collect(),
        kd: diag.iter().map(|d| 2.0 * omega * d).collect(),
    })
}

/// `segmental.precision` must lie above the floor the deadzone lets the error settle at.
fn check_segmental_precision(le: &LoadedExperiment, settings: &IlnnSettings) -> Result<()> {
    if let (Some(seg), Some(floor)) = (&le.exp.segmental, settings.error_floor())
        && seg.precision < floor
    {
        return Err(in_file(
            le,
            format!(
                "invalid `segmental.precision`: P = {:e} {unit} is below the floor the deadzone lets the error settle at, \
                 max ε/Λ = {floor:.3e} {unit}, so the horizon would never grow; raise `segmental.precision` above it, \
                 or narrow `controller.deadzone`",
                seg.precision,
                unit = le.tracked().unit()
            ),
        ));
    }
    Ok(())
}

/// The figures of the loop as run, into `report`: of the plant's own loops `plant_loops` (at
/// [`plant_loops`]' postures) where it could be linearised (with the start posture's margin `plant_margin`
/// when already computed), else of the hand model's at the true input matrix `g_true`. The margin is the
/// start posture's (what the warning and the refusal of given gains use, docs/algorithm.md); the predicted
/// contraction the slowest posture's over the motion's band; the modelled trials step through every posture.
fn loop_figures(
    le: &LoadedExperiment,
    setup: &Setup,
    settings: &IlnnSettings,
    plant_loops: Vec<ilnn_core::SampledLoop>,
    plant_margin: Option<ilnn_core::SampleRateMargin>,
    g_true: &[Vec<f64>],
    report: &mut SetupReport,
) -> Result<()> {
    let period = setup.plant.sample_period();
    let vw = setup.plant.velocity_weight();
    let gains = settings.loop_gains(&setup.reference).map_err(|e| in_file(le, e))?;
    let (loops, margin) = match (plant_loops.first(), &gains) {
        (Some(start), Some(g)) => {
            let margin = match plant_margin {
                Some(m) => m,
                None => ilnn_core::loop_margin(start, g, ilnn_core::margin::GRID).map_err(|e| in_file(le, e))?,
            };
            (plant_loops, Some(margin))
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
        if loops.len() > 1 {
            let mut slowest = margin;
            for lp in &loops[1..] {
                let m = ilnn_core::loop_margin(lp, g, ilnn_core::margin::GRID).map_err(|e| in_file(le, e))?;
                if slowest.is_none_or(|w| m.contraction > w.contraction) {
                    slowest = Some(m);
                }
            }
            report.margin_along_path = slowest;
        }
        if le.exp.task.is_none() {
            report.loop_model = Some(RunLoopModel { loops, gains: g.clone(), deadzone: settings.deadzone().to_vec() });
        }
    }
    Ok(())
}

/// The slowest contraction over the motion's band among `loops` with `gains`
/// ([`ilnn_core::plant_gains::band_contraction`]); `None` when one is not finite.
fn slowest_band(
    loops: &[ilnn_core::SampledLoop],
    gains: &ilnn_core::LoopGains,
    r: &ilnn_core::Reference,
) -> Option<f64> {
    loops.iter().try_fold(0.0f64, |worst, lp| band_contraction(lp, gains, r).map(|b| worst.max(b)))
}

/// Most MuJoCo steps the plant's loop model may take (a central difference per state and input component).
pub const LINEARISE_STEPS: usize = 200_000;

/// Postures along the reference at which the plant's own loop is linearised: evenly spaced samples
/// `p · N / (LOOP_POSTURES − 1)`, the first the initial posture.
pub const LOOP_POSTURES: usize = 4;

/// The plant's own loops for joint-space tracking: its sampled model `(F, B)` of one control period
/// ([`ilnn_core::linearise::linearise_period`], with zero input) at [`LOOP_POSTURES`] postures along the
/// reference (the first the initial state's, where the nominal is taken), each moving at the reference's peak
/// velocity, closed through the nominal the networks there start from (`along` = `nominal.along_path`'s
/// `(diagonal, scale)`: the model at that posture; else the one nominal). Empty in task space or where the
/// plant cannot be linearised at the start (the hand model's margin stands); a later posture that cannot be
/// linearised ends the list there. Moving, joint friction slides (a constant force, which linearises away); at
/// rest it would stick and hide the input (the Jaco's `frictionloss`: 0.96 predicted at rest, 0.18 measured).
fn plant_loops(
    le: &LoadedExperiment,
    setup: &mut Setup,
    settings: &IlnnSettings,
    along: Option<(bool, f64)>,
) -> Result<Vec<ilnn_core::SampledLoop>> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    if setup.layout.is_task_space() || setup.layout.state_dim() != 2 * n || !settings.margin_applies() {
        return Ok(Vec::new());
    }
    // Bounded: each linearisation simulates 2(2n + m) periods; all of them never more than one trial does,
    // nor more than LINEARISE_STEPS MuJoCo steps (so `validate` stays quick whatever the file's period).
    let periods = 2 * (2 * n + m);
    let r = &setup.reference;
    let postures =
        LOOP_POSTURES.min(r.intervals() / periods).min(LINEARISE_STEPS / (periods * setup.plant.substeps()).max(1));
    let speed = |k: usize| r.qd_at(k).iter().map(|v| v * v).sum::<f64>();
    let fastest = (0..=r.intervals()).max_by(|a, b| speed(*a).total_cmp(&speed(*b))).unwrap_or(0);
    let peak = r.qd_at(fastest).to_vec();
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
            Some((diagonal, scale)) if p > 0 => {
                let q = setup.reference.q_at(at).to_vec();
                let g0 = nominal_at(setup.plant.as_mut(), &q, diagonal, scale, rows_n).map_err(|e| in_file(le, e))?;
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
/// on the plant's model at every posture ([`ilnn_core::plant_gains::choose_gains_on_plant`]) and keep that
/// choice where it contracts faster over the motion's band at the slowest posture (replacing `chosen`). Where
/// the two models agree the hand model's choice stands (its fast path). The settings to run with, and their
/// margin at the start posture when it was computed here (the gains kept).
fn gains_on_the_plant(
    le: &LoadedExperiment,
    setup: &Setup,
    cfg: &mut ilnn_core::IlnnConfig,
    settings: IlnnSettings,
    loops: &[ilnn_core::SampledLoop],
    chosen: &mut Option<ilnn_core::GainChoice>,
) -> Result<(IlnnSettings, Option<ilnn_core::SampleRateMargin>)> {
    let Some(hand) = chosen.as_ref() else { return Ok((settings, None)) };
    let err = |e| in_file(le, e);
    let reference = &setup.reference;
    let Some(hand_gains) = settings.loop_gains(reference).map_err(err)? else { return Ok((settings, None)) };
    let mut on_plant = Vec::with_capacity(loops.len());
    for lp in loops {
        on_plant.push(ilnn_core::loop_margin(lp, &hand_gains, ilnn_core::margin::GRID).map_err(err)?);
    }
    let slowest = on_plant.iter().map(|m| m.contraction).fold(0.0, f64::max);
    let kept = |settings| Ok((settings, on_plant.first().copied()));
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
            Ok((tried_settings, None))
        }
        _ => kept(settings),
    }
}

/// Write what a build derived (`report`) into the experiment, so that its saved `experiment.toml` gives it
/// explicitly (a rerun or a resume uses the same numbers).
pub fn record_gains(le: &mut LoadedExperiment, report: &SetupReport) {
    if let Some(b) = &report.baselines {
        le.exp.baselines = b.config.clone();
    }
    if let Some(band) = report.sv_band {
        le.exp.controller.sv_band = band;
    }
    if let Some(c) = &report.gains {
        c.gains.write_into(&mut le.exp.controller);
    }
    if let Some(ns) = &report.null_space {
        le.exp.controller.null_space = Some(ns.clone());
    }
}

/// The error for given gains that break the margin: each given key with the largest common factor on the
/// given gains that keeps the margin (bisection, 30 steps).
fn refusal(
    settings: &IlnnSettings,
    given: &GainOverrides,
    reference: &ilnn_core::Reference,
    g_true: &[Vec<f64>],
    (period, vw): (f64, f64),
    margin: &ilnn_core::SampleRateMargin,
) -> String {
    let cfg = &settings.config;
    let current = Gains::of_config(cfg).expect("the margin is composite");
    let is_given = given.given();
    let scaled = |s: f64| -> Gains {
        current.clone().zip(is_given.clone()).map(|_, (v, g)| if g { v.iter().map(|v| v * s).collect() } else { v })
    };
    let ok = |s: f64| -> bool {
        let mut c = cfg.clone();
        scaled(s).write_into(&mut c);
        c.validate(settings.n, settings.m)
            .ok()
            .and_then(|st| st.sample_rate_margin_with(reference, g_true, period, vw).ok().flatten())
            .is_some_and(|m| m.verdict().is_none())
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) { lo = mid } else { hi = mid }
    }
    let keys: Vec<String> = scaled(lo)
        .zip(is_given)
        .entries()
        .into_iter()
        .filter(|(_, (_, g))| *g)
        .map(|(key, (safe, _))| format!("`{key}` ≤ {:.4}", safe.iter().copied().fold(0.0, f64::max)))
        .collect();
    format!(
        "the given gains break the sample-rate margin ({}); the largest safe values with the others unchanged: {}; \
         or leave them out to have them chosen, or pass --allow-unstable to run anyway",
        margin.verdict().unwrap_or_default(),
        keys.join(", ")
    )
}

/// `nominal.along_path`: the model's input matrix at the measured posture (a separate model instance).
struct ModelNominal {
    plant: Box<dyn ExperimentPlant>,
    layout: ilnn_core::StateLayout,
    diagonal: bool,
}

impl NominalModel for ModelNominal {
    fn input_matrix(&mut self, x: &[f64], out: &mut [f64]) -> Result<(), ilnn_core::CoreError> {
        let q = self.layout.joint_positions(x);
        let g = self
            .plant
            .input_matrix(q, self.diagonal)
            .map_err(|e| ilnn_core::CoreError::PlantSetup(ilnn_core::PlantError::Simulator(e.to_string())))?;
        for (o, v) in out.iter_mut().zip(g.into_iter().flatten()) {
            *o = v;
        }
        Ok(())
    }
}
