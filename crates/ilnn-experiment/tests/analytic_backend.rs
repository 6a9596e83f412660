//! Experiments on plants that are not MuJoCo: the analytic two-link arm from a file (`[plant] backend =
//! "analytic"`), and a plant of the user's own given to `Experiment::with_plant` (a pendulum written in this
//! file). None of it needs MuJoCo: CI runs this file with `--no-default-features`.

use ilnn_core::plants::testing::check_plant;
use ilnn_core::problem::plant::{check_finite_input, check_finite_state, check_len};
use ilnn_core::{ArmDynamics, Plant, PlantError, StepInfo, TwoLinkArm, TwoLinkParams};
use ilnn_experiment::{ControllerKind, Experiment, ExperimentPlant, PlantQueryError, Silent, inverse_mass};

const EXAMPLE: &str = "../../examples/analytic_two_link.toml";

fn bits(o: &ilnn_experiment::Outcome) -> Vec<u64> {
    o.errors().unwrap().iter().map(|e| e.to_bits()).collect()
}

#[test]
fn the_analytic_example_learns_below_1e4_from_trial_1_with_the_defaults() -> ilnn_experiment::Result<()> {
    let outcome = Experiment::from_file(EXAMPLE)?.run()?;
    assert!(!outcome.diverged());
    assert_eq!(outcome.first_trial_below(1e-4)?, Some(1), "{:?}", outcome.errors());
    assert!(outcome.final_error().unwrap() < 1e-6, "{:?}", outcome.errors());
    let s = outcome.summary();
    assert_eq!(s.run.joints, ["shoulder", "elbow"]);
    assert_eq!(s.run.model, "analytic two-link arm");
    assert!(s.gains.is_some(), "the gains were chosen from the analytic model");
    // The file's backend is the same plant as `TwoLinkArm` given by hand: the same errors to the bit.
    let by_hand = Experiment::from_file(EXAMPLE)?
        .with_plant("the core's two-link arm", || {
            Ok(Box::new(TwoLinkArm::new(TwoLinkParams::default())?) as Box<dyn ExperimentPlant>)
        })
        .run()?;
    assert_eq!(bits(&by_hand), bits(&outcome));
    Ok(())
}

#[test]
fn the_baselines_run_on_the_analytic_arm_computed_torque_on_its_exact_model() -> ilnn_experiment::Result<()> {
    let exp = Experiment::from_file(EXAMPLE)?.with_trials(3);
    let cmp = exp.compare(&[ControllerKind::PD, ControllerKind::CT], &mut Silent)?;
    let last = |k| cmp.get(k).unwrap().final_error().unwrap();
    // Computed torque inverts the plant's own model (a second instance from the same backend): only the
    // zero-order hold of one 1 ms sample is left, far below PD's lag.
    assert!(last(ControllerKind::CT) < 1e-5, "ct {:e}", last(ControllerKind::CT));
    assert!(last(ControllerKind::PD) > 100.0 * last(ControllerKind::CT), "pd {:e}", last(ControllerKind::PD));
    Ok(())
}

#[test]
fn keys_that_do_not_apply_to_the_analytic_arm_are_named() {
    let with = |plant: &str| {
        let text = format!(
            "[plant]\nbackend = \"analytic\"\n{plant}\n[reference]\nkind = \"rest_to_rest\"\nduration = 0.5\n\
             start = [0.0, 0.0]\ngoal = [0.1, 0.1]\n"
        );
        Experiment::from_toml(&text, ".").and_then(|e| e.run()).unwrap_err().to_string()
    };
    let e = with("gravity = [0.0, 0.0, -9.8]");
    assert!(e.contains("`plant.gravity`") && e.contains("[plant.analytic]"), "{e}");
    let e = with("joints = [\"a\", \"b\"]");
    assert!(e.contains("`plant.joints`"), "{e}");
    let e = with("[plant.analytic]\np = [1.0, 1.0, 5.0, 1.0, 1.0]");
    assert!(e.contains("`plant.analytic.p`") && e.contains("positive definite"), "{e}");
    let e = with("[plant.analytic]\nmass = 1.0");
    assert!(e.contains("analytic") && e.contains("mass"), "{e}");
    let text = "[plant]\nbackend = \"bullet\"\n[reference]\nkind = \"rest_to_rest\"\nduration = 0.5\nstart = [0.0]\ngoal = [0.1]\n";
    let e = Experiment::from_toml(text, ".").unwrap_err().to_string();
    assert!(e.contains("backend") && e.contains("mujoco") && e.contains("analytic"), "{e}");
}

/// A pendulum of the user's own: `m l² θ̈ + b θ̇ + m g l sin θ = τ`, integrated by semi-implicit Euler with
/// `steps` steps per sample.
struct Pendulum {
    x: [f64; 2],
    period: f64,
    steps: usize,
}

const MASS: f64 = 0.8;
const LENGTH: f64 = 0.4;
const DAMPING: f64 = 0.05;

impl Pendulum {
    fn new() -> Self {
        Self { x: [0.0; 2], period: 0.002, steps: 4 }
    }
}

impl Plant for Pendulum {
    fn state_dim(&self) -> usize {
        2
    }
    fn input_dim(&self) -> usize {
        1
    }
    fn sample_period(&self) -> f64 {
        self.period
    }
    fn reset(&mut self, x0: &[f64]) -> Result<(), PlantError> {
        check_len("x0", x0.len(), 2)?;
        check_finite_state(x0)?;
        self.x = [x0[0], x0[1]];
        Ok(())
    }
    fn state(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x);
    }
    fn step(&mut self, u: &[f64]) -> Result<StepInfo, PlantError> {
        check_len("u", u.len(), 1)?;
        check_finite_input(u)?;
        let h = self.period / self.steps as f64;
        for _ in 0..self.steps {
            let [q, qd] = self.x;
            let qdd = (u[0] - DAMPING * qd - MASS * 9.81 * LENGTH * q.sin()) / (MASS * LENGTH * LENGTH);
            let qd = qd + h * qdd;
            self.x = [q + h * qd, qd];
        }
        check_finite_state(&self.x)?;
        Ok(StepInfo::default())
    }
    fn velocity_weight(&self) -> f64 {
        0.5 * (1.0 + 1.0 / self.steps as f64)
    }
}

impl ArmDynamics for Pendulum {
    fn dof(&self) -> usize {
        1
    }
    fn mass_matrix(&mut self, _: &[f64], out: &mut [f64]) {
        out[0] = MASS * LENGTH * LENGTH;
    }
    fn bias_forces(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        out[0] = DAMPING * qd[0] + MASS * 9.81 * LENGTH * q[0].sin();
    }
}

impl ExperimentPlant for Pendulum {
    fn joint_names(&self) -> Vec<String> {
        vec!["pivot".into()]
    }
    fn tracked(&self) -> usize {
        1
    }
    fn input_matrix(&mut self, q: &[f64], diagonal: bool) -> Result<Vec<Vec<f64>>, PlantQueryError> {
        inverse_mass(self, q, diagonal)
    }
    fn state_at_posture(&mut self, q: &[f64]) -> Vec<f64> {
        vec![q[0], 0.0]
    }
    fn substeps(&self) -> usize {
        self.steps
    }
}

#[test]
fn a_users_own_plant_is_driven_by_the_experiment_and_learns() -> ilnn_experiment::Result<()> {
    check_plant(&mut Pendulum::new(), &[0.1, 0.0], 0.05, 200).unwrap();
    let text = r#"
        trials = 12
        [plant]
        backend = "external"
        [reference]
        kind = "rest_to_rest"
        duration = 1.5
        start = [0.0]
        goal = [1.2]
    "#;
    let exp = Experiment::from_toml(text, ".")?.with_plant("pendulum", || Ok(Box::new(Pendulum::new())));
    let outcome = exp.run()?;
    assert!(!outcome.diverged());
    assert_eq!(outcome.summary().run.joints, ["pivot"]);
    assert_eq!(outcome.summary().run.sample_period, 0.002, "the plant's own period");
    let errors = outcome.errors()?;
    // Measured: 7.6e-4 rad in trial 0, below 1e-4 from trial 2, 7.1e-7 rad at the deadzone's floor.
    let first = outcome.first_trial_below(1e-4)?.expect("below 1e-4 rad");
    assert!(first <= 3, "below 1e-4 rad from trial {first}: {errors:?}");
    assert!(errors[0] > 1e-4, "trial 0 is the feedback alone: {:e}", errors[0]);
    assert!(outcome.final_error().unwrap() < 2e-6, "{errors:?}");
    // The loop model is built from the user's plant (linearised as any plant) and predicts what it does.
    let s = outcome.summary();
    let (measured, modelled) = (s.measured_contraction.unwrap(), s.modelled_contraction.unwrap());
    assert!(measured / modelled < 2.0 && modelled / measured < 2.0, "measured {measured}, modelled {modelled}");
    // Computed torque has the pendulum's exact model (another instance from the same factory).
    let ct = exp.run_controller(ControllerKind::CT, &mut Silent)?.final_error().unwrap();
    assert!(ct < 1e-4, "computed torque on the exact model: {ct:e} rad");
    // Without the plant, `external` is refused, naming the call that gives it.
    let e = Experiment::from_toml(text, ".")?.run().unwrap_err().to_string();
    assert!(e.contains("with_plant"), "{e}");
    Ok(())
}

#[test]
fn a_saved_analytic_run_resumes_bit_identically() -> ilnn_experiment::Result<()> {
    let dir = tempfile::tempdir().unwrap();
    let (part, whole) = (dir.path().join("part"), dir.path().join("whole"));
    Experiment::from_file(EXAMPLE)?.with_trials(3).run_saving(&part, false, &mut Silent)?;
    let resumed = ilnn_experiment::resume(&part, Some(6), &mut Silent, None)?;
    let straight = Experiment::from_file(EXAMPLE)?.with_trials(6).run_saving(&whole, false, &mut Silent)?;
    assert_eq!(bits(&resumed), bits(&straight));
    for f in ["trials.csv", "checkpoint.json"] {
        assert_eq!(std::fs::read(part.join(f)).unwrap(), std::fs::read(whole.join(f)).unwrap(), "{f}");
    }
    Ok(())
}
