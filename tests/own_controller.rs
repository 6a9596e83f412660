//! A controller of the user's own crate, written in this file alone and registered with the library: a PID
//! baseline (`τ = K_p e + K_d ė + K_i ∫e dt`, the integral reset every trial), configured by
//! `[baselines.pid]` of the experiment, its feedback derived from the model like the built-in baselines', and
//! compared with them. Nothing in the workspace names it.

use ilnn_experiment::core::{
    Baseline, ConfigError, Controller, CoreError, ExactModel, FeedbackScale, Learner, Reference,
};
use ilnn_experiment::{BaselineEntry, ControllerKind, Experiment, Silent};
use serde::{Deserialize, Serialize};

/// `[baselines.pid]`: gains per joint (one value is used for every joint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct PidConfig {
    /// Proportional gain, N·m/rad.
    kp: Vec<f64>,
    /// Derivative gain, N·m·s/rad.
    kd: Vec<f64>,
    /// Integral gain, N·m/(rad·s).
    ki: Vec<f64>,
}

impl Default for PidConfig {
    fn default() -> Self {
        Self { kp: vec![400.0], kd: vec![40.0], ki: vec![0.0] }
    }
}

/// The gains, one per joint.
struct PidSettings {
    kp: Vec<f64>,
    kd: Vec<f64>,
    ki: Vec<f64>,
}

/// PID feedback on the joint errors.
struct Pid {
    s: PidSettings,
    reference: Reference,
    integral: Vec<f64>,
}

fn per_joint(key: &str, v: &[f64], dof: usize) -> Result<Vec<f64>, ConfigError> {
    match v.len() {
        1 => Ok(vec![v[0]; dof]),
        n if n == dof => Ok(v.to_vec()),
        n => Err(ConfigError::new(format!("baselines.pid.{key}"), format!("{n} values for {dof} joints"))),
    }
}

impl Controller for Pid {
    fn name(&self) -> &str {
        "pid"
    }
    fn begin_trial(&mut self, _: usize) -> Result<(), CoreError> {
        self.integral.iter_mut().for_each(|v| *v = 0.0);
        Ok(())
    }
    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let dof = self.reference.tracked;
        for (j, uj) in u.iter_mut().enumerate() {
            let e = self.reference.q_at(k)[j] - x[j];
            let ed = self.reference.qd_at(k)[j] - x[dof + j];
            *uj = self.s.kp[j] * e + self.s.kd[j] * ed;
            if self.s.ki[j] != 0.0 {
                self.integral[j] += e * self.reference.period;
                *uj += self.s.ki[j] * self.integral[j];
            }
        }
        Ok(())
    }
    fn parameter_count(&self) -> usize {
        0
    }
}

impl Learner for Pid {
    type State = ();
    fn learned_state(&self) -> Option<()> {
        None
    }
    fn restore_state(&mut self, _: ()) -> Result<(), CoreError> {
        Ok(())
    }
}

impl Baseline for Pid {
    const NAME: &'static str = "pid";
    const SUMMARY: &'static str = "PID feedback (a controller of the user's crate)";
    type Config = PidConfig;
    type Settings = PidSettings;
    fn check(c: &PidConfig, r: &Reference) -> Result<PidSettings, ConfigError> {
        Ok(PidSettings {
            kp: per_joint("kp", &c.kp, r.tracked)?,
            kd: per_joint("kd", &c.kd, r.tracked)?,
            ki: per_joint("ki", &c.ki, r.tracked)?,
        })
    }
    fn build(s: PidSettings, r: &Reference, _: ExactModel<'_>) -> Result<Self, CoreError> {
        Ok(Self { integral: vec![0.0; r.tracked], s, reference: r.clone() })
    }
    fn derive_feedback(c: &mut PidConfig, s: &FeedbackScale, given: &dyn Fn(&str) -> bool) -> Vec<&'static str> {
        let mut set = Vec::new();
        if !given("kp") {
            c.kp = s.stiffness();
            set.push("kp");
        }
        if !given("kd") {
            c.kd = s.damping();
            set.push("kd");
        }
        set
    }
    fn describe_feedback(c: &PidConfig) -> String {
        format!("kp={:?} kd={:?} ki={:?}", c.kp, c.kd, c.ki)
    }
}

/// The demo arm under gravity, a 1 s reach from `[0, 0]` to `goal` at 2 ms, with `extra` appended.
fn experiment_to(goal: &str, extra: &str) -> ilnn_experiment::Result<Experiment> {
    let text = format!(
        r#"
        trials = 2
        [plant]
        model = "../models/two_link_arm.xml"
        control_period = 0.002
        [reference]
        kind = "rest_to_rest"
        duration = 1.0
        start = [0.0, 0.0]
        goal = {goal}
        {extra}
    "#
    );
    Experiment::from_toml(&text, "examples")
}

/// [`experiment_to`] the goal `[0.5, -0.4]`.
fn experiment(extra: &str) -> ilnn_experiment::Result<Experiment> {
    experiment_to("[0.5, -0.4]", extra)
}

fn bits(o: &ilnn_experiment::Outcome) -> Vec<u64> {
    o.errors().unwrap().iter().map(|e| e.to_bits()).collect()
}

#[test]
fn a_controller_of_the_users_crate_runs_beside_the_builtin_ones() -> ilnn_experiment::Result<()> {
    let exp = experiment("")?.with_controller(BaselineEntry::<Pid>::new())?;
    assert_eq!(
        exp.registry().names(),
        "ilnn, rbf, pd, pd-ilc, ct, osc, task-pd, noilc, gradient-ilc, inversion-ilc, model-free-ilc, pid"
    );
    let pid = exp.registry().parse("pid").unwrap();
    assert_eq!(pid, ControllerKind::of::<Pid>());
    let cmp = exp.compare(&[ControllerKind::PD, pid], &mut Silent)?;
    let (pd, pid_run) = (cmp.get(ControllerKind::PD).unwrap(), cmp.get(pid).unwrap());
    // With K_i = 0 the PID is the PD law, and its feedback is derived from the model by the same rule: the
    // same torques, so the same errors to the bit.
    assert_eq!(bits(pid_run), bits(pd));
    let derived = pid_run.summary().baseline_settings.as_ref().expect("its derived feedback is reported");
    let pd_derived = pd.summary().baseline_settings.as_ref().unwrap();
    assert_eq!(derived["kp"], pd_derived["kp"], "K_p = ω² M̄ for both");
    assert_eq!(derived["ki"], serde_json::json!([0.0]));
    Ok(())
}

/// `|q_d − q|` at the last sample of the last trial, the largest over the joints, rad.
fn end_error(o: &ilnn_experiment::Outcome) -> f64 {
    let (_, t) = o.log().traces.last().expect("the last trace is kept");
    let at = t.q.len() - t.tracked;
    (0..t.tracked).map(|j| (t.q_des[at + j] - t.q[at + j]).abs()).fold(0.0, f64::max)
}

#[test]
fn its_section_is_read_from_the_experiment_and_an_integral_removes_the_gravity_offset() -> ilnn_experiment::Result<()> {
    // Holding the start posture `[0, 0]` (the arm horizontal) with the same PD gains for both: gravity holds
    // the PD arm off it by 0.093 rad after 1 s, the PID's integral (K_i = 1000) pulls it back to 8e-4 rad.
    let gains = "kp = [400.0]\nkd = [40.0]";
    let exp =
        experiment_to("[0.0, 0.0]", &format!("[baselines.pd]\n{gains}\n[baselines.pid]\n{gains}\nki = [1000.0]"))?
            .with_controller(BaselineEntry::<Pid>::new())?;
    let pid = ControllerKind::of::<Pid>();
    let cmp = exp.compare(&[ControllerKind::PD, pid], &mut Silent)?;
    let (pd, with_integral) = (end_error(cmp.get(ControllerKind::PD).unwrap()), end_error(cmp.get(pid).unwrap()));
    assert!(pd > 1e-3, "PD leaves a gravity offset: {pd:e} rad");
    assert!(with_integral < 0.05 * pd, "PID {with_integral:e} rad against PD {pd:e} rad");
    Ok(())
}

#[test]
fn its_settings_are_checked_and_an_unregistered_section_is_refused() -> ilnn_experiment::Result<()> {
    // A misspelt key of its section names the section.
    let exp = experiment("[baselines.pid]\nkq = [1.0]")?.with_controller(BaselineEntry::<Pid>::new())?;
    let e = exp.compare(&[ControllerKind::of::<Pid>()], &mut Silent).unwrap_err().to_string();
    assert!(e.contains("baselines.pid") && e.contains("kq"), "{e}");
    // Without the registration, the section belongs to nobody: refused, naming it, before anything runs.
    let e = experiment("[baselines.pid]\nkp = [1.0]")?.run().unwrap_err().to_string();
    assert!(e.contains("baselines.pid") && e.contains("with_controller"), "{e}");
    // A name taken is refused.
    let e = experiment("")?.with_controller(BaselineEntry::<Pid>::new())?.with_controller(BaselineEntry::<Pid>::new());
    assert!(e.unwrap_err().to_string().contains("`pid` is registered already"));
    Ok(())
}
