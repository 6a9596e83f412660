//! The ILNN's settings for an experiment's plant: the nominal from the model, the gains not given chosen
//! from the model and the sample period, the projection band, the checks against the margin; and its build.

use ilnn_core::{Formulation, GainOverrides, Gains, Ilnn, IlnnSettings, NominalF, NominalG, Safety, choose_gains};

use crate::config::loaded::LoadedExperiment;
use crate::error::Result;
use crate::setup::experiment_setup::{Setup, in_file};
use crate::setup::model_nominal::{
    ModelNominal, NominalSource, input_matrix_with, nominal_at, tracked_rows, with_position_rows,
};
use crate::setup::period_inertia::nominal_inertia;
use crate::setup::report::{IlnnReport, SetupReport};
use crate::setup::task_law::default_task_law;

/// Build the ILNN for the experiment: its settings as [`ilnn_settings`] derives them, and, for a nominal
/// along the path, each network's `Ĝ_0[k]` from the model; with what was derived.
pub fn build_ilnn(le: &LoadedExperiment, setup: &mut Setup) -> Result<(Ilnn, SetupReport)> {
    let IlnnDerived { settings, along, report, extra } = ilnn_settings(le, setup)?;
    let mut ilnn = Ilnn::new(settings, &setup.reference).map_err(|e| in_file(le, e))?;
    if let Some(limits) = setup.plant.input_limits() {
        // What is learned does not wind up past the motors' limits (`controller.anti_windup`).
        ilnn.set_input_limits(&limits);
    }
    if let Some((diagonal, scale)) = along
        && le.exp.task.is_none()
    {
        // Joint space: each network's Ĝ_0[k] from the model at the reference posture q_des(t_k).
        let source = NominalSource { diagonal, scale, extra };
        for k in 0..setup.reference.intervals() {
            let n = tracked_rows(le, setup.plant.tracked());
            let g = nominal_at(setup.plant.as_mut(), setup.reference.q_at(k), &source, n)
                .map_err(|e| in_file(le, format!("sample {k} of the reference: {e}")))?;
            ilnn.set_nominal_at(k, &g);
        }
    } else if let Some((diagonal, scale)) = along {
        // Task space: the posture is known only once measured, at the first visit of each network.
        let model = ModelNominal { plant: le.plant()?, layout: setup.layout, diagonal, extra };
        ilnn.set_nominal_model(Box::new(model), scale);
    }
    if let NominalG::Model { f: NominalF::Model, diagonal, .. } = le.exp.controller.nominal {
        // f̂_0 from the model's drift where each network first acts (not in the paper).
        if matches!(le.exp.controller.formulation, Formulation::Literal { .. }) {
            return Err(in_file(
                le,
                "invalid `controller.nominal.f`: `\"model\"` needs the composite formulation (the literal one \
                 tracks [q; q̇], whose drift rows are not an arm model's); remove it or use `formulation.kind = \"composite\"`",
            ));
        }
        ilnn.set_drift_model(Box::new(ModelNominal {
            plant: le.plant()?,
            layout: setup.layout,
            diagonal,
            extra: None,
        }));
    }
    Ok((ilnn, report))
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
    /// The control period's inertia `D_T` a `model` nominal adds to `M` (`None`: the rigid body's `M`;
    /// `setup::period_inertia`, reported in [`IlnnReport::nominal`]).
    pub extra: Option<ilnn_core::nalgebra::DMatrix<f64>>,
}

/// The ILNN's validated settings for the experiment's plant: a `model` nominal derived from it at the
/// initial posture, the gains the file does not give chosen from the model and the sample period, and the
/// figures of the loop as run (the sample-rate margin against the plant's true input matrix at the initial
/// posture, the predicted contraction, the loop model).
///
/// Given gains that break that margin (contraction above 1.05 or an unstable feedback) are refused with
/// the largest safe values, unless `le.allow_unstable`.
pub fn ilnn_settings(le: &LoadedExperiment, setup: &mut Setup) -> Result<IlnnDerived> {
    ilnn_settings_from(le, setup, false)
}

/// [`ilnn_settings`] with an `auto` nominal on the rigid body's `M` and the paper's least-norm task law when
/// `rigid` (what the baselines' derived feedback follows: the control period's inertia and the task law's
/// metric are the ILNN's, not properties of the arm that should change their bandwidth).
pub(crate) fn ilnn_settings_from(le: &LoadedExperiment, setup: &mut Setup, rigid: bool) -> Result<IlnnDerived> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    let mut report = SetupReport::default();
    let mut ilnn = IlnnReport::default();
    let q0 = setup.q0();
    if setup.layout.is_task_space() {
        report.task_path =
            crate::plant::task_path::check_path(setup.plant.as_mut(), setup.layout, &setup.reference, &setup.x0).ok();
    }
    let (task, path) = (setup.layout.is_task_space(), report.task_path.as_ref());
    report.limits = crate::setup::feasibility::limit_warnings(setup.plant.as_mut(), &setup.reference, task, path);
    let inertia = nominal_inertia(le, setup, rigid)?;
    ilnn.nominal.clone_from(&inertia);
    let names = setup.plant.joint_names();
    ilnn.dry_friction = names.into_iter().zip(setup.plant.dry_friction()).filter(|(_, f)| *f > 0.0).collect();
    let extra = inertia.and_then(|i| i.extra);
    if le.exp.controller.input_weight.is_empty() && !rigid {
        ilnn.task_law = default_task_law(setup.plant.as_mut(), &q0, setup.layout.is_task_space());
    }
    let along = nominal_along(le, ilnn.task_law.as_mut());
    let source = along.map(|(diagonal, scale)| NominalSource { diagonal, scale, extra: extra.clone() });
    let weights = ilnn.task_law.as_ref().and_then(|t| t.weights.as_deref());
    let (mut cfg, template) = resolved_config(le, setup, &q0, extra.as_ref(), weights)?;
    if template.margin_applies() && !le.given.gains.all_given() {
        let path = report.task_path.as_ref();
        report.gains = hand_model_gains(le, setup, &template, &q0, (source.as_ref(), extra.as_ref()), path)?;
        if let Some(c) = &report.gains {
            c.gains.write_into(&mut cfg);
        }
    }
    ilnn.sv_band = (!le.given.sv_band).then_some(cfg.sv_band);
    let mut settings = cfg.validate(n, m).map_err(|e| in_file(le, e))?;
    // The plant's own loop at postures along the reference (its `Ĝ_0⁺` does not depend on the gains, so it
    // serves every gain choice), and its margin once the gains are final.
    let path = report.task_path.as_ref();
    let at = |setup: &mut Setup, postures| {
        crate::setup::plant_loop::plant_loops(le, setup, &settings, source.as_ref(), (extra.as_ref(), path), postures)
    };
    let plant_loops = at(setup, crate::setup::plant_loop::LOOP_POSTURES)?;
    // The modelled trials step through more postures (the loop changes along the trial).
    let model_loops =
        if plant_loops.is_empty() { Vec::new() } else { at(setup, crate::setup::plant_loop::MODEL_POSTURES)? };
    let mut plant_margins = Vec::new();
    if !plant_loops.is_empty() {
        (settings, plant_margins) = crate::setup::plant_loop::gains_on_the_plant(
            le,
            setup,
            &mut cfg,
            settings,
            &plant_loops,
            &mut report.gains,
        )?;
    }
    if let Some(ns) = default_null_space(setup, &cfg, &q0) {
        cfg.null_space = Some(ns.clone());
        ilnn.null_space = Some(ns);
        settings = cfg.validate(n, m).map_err(|e| in_file(le, e))?;
    }
    settings.check_against(&setup.reference, setup.plant.state_dim()).map_err(|e| in_file(le, e))?;
    check_segmental_precision(le, &settings)?;
    ilnn.error_floor = settings.error_floor();
    // The true input matrix of the hand model's margin: in task space, where no plant loop is linearised, the
    // period's `J (M + D_T)⁻¹` when the nominal takes it (the rigid `J M⁻¹` would misstate the margin).
    let task_extra = extra.as_ref().filter(|_| setup.layout.is_task_space());
    let g_true = input_matrix_with(setup.plant.as_mut(), &q0, false, task_extra).map_err(|e| in_file(le, e))?;
    let loops = (plant_loops, model_loops);
    crate::setup::plant_loop::loop_figures(le, setup, &settings, loops, plant_margins, &g_true, &mut ilnn)?;
    if let Some(margin) = ilnn.margin
        && margin.verdict().is_some()
        && !le.allow_unstable
        && le.given.gains.any_given()
    {
        let period = (setup.plant.sample_period(), setup.plant.velocity_weight());
        return Err(in_file(le, refusal(&settings, &le.given.gains, &setup.reference, &g_true, period, &margin)));
    }
    report.ilnn = Some(ilnn);
    Ok(IlnnDerived { settings, along, report, extra })
}

/// `(diagonal, scale)` of a `model` nominal taken along the path: as the file asks, or, when the file gives no
/// nominal and the default task law weighs the inputs (`law`, whose `along_path` it then sets), the default
/// nominal along the path too: the weighted law `S (Ĝ S)⁺` follows `Ĝ`'s posture more closely than the least
/// norm, and a nominal taken at `q_0` only misleads it where the arm has moved (the ROS Panda's error grew back
/// after trial 30 with it, and holds with the nominal along the path; docs/task-space.md).
fn nominal_along(le: &LoadedExperiment, law: Option<&mut crate::setup::task_law::TaskLaw>) -> Option<(bool, f64)> {
    match le.exp.controller.nominal {
        NominalG::Model { along_path: true, diagonal, scale, .. } => Some((diagonal, scale)),
        NominalG::Model { diagonal, scale, .. } if !le.given.nominal => {
            let law = law.filter(|l| l.weights.is_some())?;
            law.along_path = true;
            Some((diagonal, scale))
        }
        _ => None,
    }
}

/// The file's `[controller]` with a `model` nominal taken from the plant at `q0`, the task law's default
/// `weights` when the file gives no `input_weight` (`setup::task_law`) and, when the file gives none, the
/// projection band set around it; and its settings validated with the gains as they stand (`Ĝ_0`
/// does not depend on the gains, so they give `A_p` for the gain search).
fn resolved_config(
    le: &LoadedExperiment,
    setup: &mut Setup,
    q0: &[f64],
    extra: Option<&ilnn_core::nalgebra::DMatrix<f64>>,
    weights: Option<&[f64]>,
) -> Result<(ilnn_core::IlnnConfig, IlnnSettings)> {
    let (n, m) = (setup.plant.tracked(), setup.plant.input_dim());
    let mut cfg = le.exp.controller.clone();
    if let Some(w) = weights {
        cfg.input_weight = w.to_vec();
    }
    if let NominalG::Model { diagonal, .. } = cfg.nominal {
        let rows = input_matrix_with(setup.plant.as_mut(), q0, diagonal, extra).map_err(|e| in_file(le, e))?;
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
/// the damped least-squares IK's of the reference (`path`, [`crate::plant::task_path`]) where it was solved. With
/// `nominal.along_path` (`along`) each posture's loop has the nominal taken there.
fn hand_model_gains(
    le: &LoadedExperiment,
    setup: &mut Setup,
    template: &IlnnSettings,
    q0: &[f64],
    (along, extra): (Option<&NominalSource>, Option<&ilnn_core::nalgebra::DMatrix<f64>>),
    path: Option<&crate::plant::task_path::PathCheck>,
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
    } else if let Some(path) = path {
        postures.extend(path.postures_along(GAIN_POSTURES));
    }
    let mut a_list = Vec::new();
    for q in &postures {
        let g = input_matrix_with(setup.plant.as_mut(), q, false, extra).map_err(|e| in_file(le, e))?;
        let a = match along {
            Some(source) => {
                let g0 = nominal_at(setup.plant.as_mut(), q, source, rows_n).map_err(|e| in_file(le, e))?;
                template.loop_input_with(&g, &g0, period)
            }
            None => template.loop_input(&g, period),
        };
        a_list.extend(a);
    }
    choose_gains(template, &le.given.gains, &setup.reference, &a_list, period, vw, Safety::default())
        .map_err(|e| in_file(le, e))
}

/// How far below the task's feedback bandwidth `ω` the default null-space posture term acts (the
/// baselines' posture terms use the same separation): `ω_ns = ω / NULL_SPACE_SEPARATION`, a decade, so it
/// settles the redundant joints on a slower time scale than the task's feedback, which it would otherwise
/// fight through the inexact projection, and stays far inside the sample-rate bound `ωT`.
pub use ilnn_baselines::NULL_SPACE_SEPARATION;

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

/// Write what a build derived (`report`) into the experiment, so that its saved `experiment.toml` gives it
/// explicitly (a rerun or a resume uses the same numbers).
pub fn record_gains(le: &mut LoadedExperiment, report: &SetupReport) {
    if let Some(b) = &report.baseline {
        le.exp.baselines = b.derivation.config.clone();
    }
    if let Some(band) = report.ilnn_figure(|i| i.sv_band) {
        le.exp.controller.sv_band = band;
    }
    if let Some(c) = &report.gains {
        c.gains.write_into(&mut le.exp.controller);
    }
    if let Some(ns) = report.ilnn.as_ref().and_then(|i| i.null_space.as_ref()) {
        le.exp.controller.null_space = Some(ns.clone());
    }
    if let Some(law) = report.ilnn.as_ref().and_then(|i| i.task_law.as_ref()) {
        if let Some(w) = &law.weights {
            le.exp.controller.input_weight.clone_from(w);
        }
        if let (true, NominalG::Model { along_path, .. }) = (law.along_path, &mut le.exp.controller.nominal) {
            *along_path = true;
        }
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
