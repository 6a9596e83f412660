//! The ILNN as a registry entry: configured by `[controller]`, checked and built with the plant
//! ([`crate::plumbing::ilnn_settings`], [`crate::build_ilnn`]), the one controller that tracks task space.

use ilnn_core::{ConfigError, CoreError, ExactModel, FeedbackScale, Formulation, Ilnn, IlnnConfig, Reference};

use crate::config::baselines_config::BaselinesConfig;
use crate::config::loaded::LoadedExperiment;
use crate::controllers::built::Built;
use crate::controllers::registry::{BuildContext, ControllerEntry};
use crate::controllers::runnable::Runnable;
use crate::error::Result;
use crate::kind::ControllerKind;
use crate::setup::experiment_setup::Setup;
use crate::setup::ilnn_setup::build_ilnn;
use crate::setup::report::SetupReport;

/// The iterative learning neural network controller's entry.
pub(crate) struct IlnnEntry;

impl ControllerEntry for IlnnEntry {
    fn kind(&self) -> ControllerKind {
        ControllerKind::ILNN
    }

    fn summary(&self) -> &'static str {
        "the iterative learning neural network controller"
    }

    fn section(&self) -> Option<&str> {
        None
    }

    fn task_space(&self) -> bool {
        true
    }

    fn check(&self, _: &BaselinesConfig, _: &Reference) -> std::result::Result<(), ConfigError> {
        Ok(())
    }

    fn derive_feedback(
        &self,
        _: &mut BaselinesConfig,
        _: &FeedbackScale,
        _: &dyn Fn(&str) -> bool,
    ) -> std::result::Result<Vec<String>, ConfigError> {
        Ok(vec![])
    }

    fn section_json(&self, _: &BaselinesConfig) -> Option<serde_json::Value> {
        None
    }

    fn describe_feedback(&self, le: &LoadedExperiment) -> String {
        let v = |x: &[f64]| format!("[{}]", x.iter().map(|g| format!("{g:.4}")).collect::<Vec<_>>().join(" "));
        match &le.exp.controller.formulation {
            Formulation::Composite { lambda, kp, kd } => {
                format!("lambda={} kp={} kd={} (1/s, 1/s², 1/s)", v(lambda), v(kp), v(kd))
            }
            Formulation::Literal { k1 } => format!("k1={} (1/s)", v(k1)),
        }
    }

    fn build(&self, cx: &BuildContext<'_>, setup: &mut Setup) -> Result<Built> {
        let (ilnn, report) = build_ilnn(cx.le, setup)?;
        Ok(Built { kind: ControllerKind::ILNN, controller: Box::new(ilnn), report })
    }

    /// The scenario against the deadzone, the plant's, the margin's verdict, and gains that miss the
    /// safety factor.
    fn warnings(&self, le: &LoadedExperiment, report: &SetupReport) -> Vec<String> {
        let mut warnings = scenario_warnings(le);
        warnings.extend(le.plant_warnings());
        warnings.extend(report.ilnn_figure(|i| i.margin).and_then(|m| m.verdict()));
        warnings.extend(report.task_path.as_ref().map(crate::plant::task_path::path_warnings).unwrap_or_default());
        warnings.extend(report.limits.iter().cloned());
        if let Some(g) = report.gains.as_ref().filter(|g| !g.within_safety) {
            warnings.push(format!(
                "no gains of the automatic family keep the safety factor (contraction ≤ {}, gain margin {}) at \
                 every posture checked; using the least bad: {}; give a closer nominal (`controller.nominal`) or a \
                 shorter `plant.control_period`",
                g.safety.contraction,
                g.safety.gain_margin,
                g.describe()
            ));
        }
        warnings
    }

    fn build_standalone(
        &self,
        settings: Option<&serde_json::Value>,
        reference: &Reference,
        _: ExactModel<'_>,
    ) -> std::result::Result<Box<dyn Runnable>, CoreError> {
        let n = reference.tracked;
        let config: IlnnConfig = crate::controllers::registry::section_settings(settings, "controller")?;
        let checked = config.validate(n, n)?;
        checked.check_against(reference, 2 * n)?;
        Ok(Box::new(Ilnn::new(checked, reference)?))
    }
}

/// Warnings about the scenario against the ILNN's deadzone (the theory needs every trial to start inside the
/// deadzone).
fn scenario_warnings(le: &LoadedExperiment) -> Vec<String> {
    let Some(sc) = &le.exp.scenario else { return vec![] };
    let c = &le.exp.controller;
    let eps = c.deadzone.iter().copied().fold(f64::INFINITY, f64::min);
    let bound = match &c.formulation {
        Formulation::Composite { lambda, .. } => {
            sc.initial_error_qd + lambda.iter().copied().fold(0.0, f64::max) * sc.initial_error_q
        }
        Formulation::Literal { .. } => sc.initial_error_q.max(sc.initial_error_qd),
    };
    if bound > eps {
        vec![format!(
            "initial-state errors up to {bound:.3e} (in the units of the learning error) exceed the deadzone ε = {eps:.3e}: \
             trials do not start inside the deadzone, so the error cannot settle at the deadzone floor"
        )]
    } else {
        vec![]
    }
}
