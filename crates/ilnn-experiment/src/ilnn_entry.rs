//! The ILNN as a registry entry: configured by `[controller]`, checked and built with the plant
//! ([`crate::ilnn_settings`], [`crate::build_ilnn`]), the one controller that tracks task space.

use ilnn_core::{ConfigError, CoreError, ExactModel, FeedbackScale, Formulation, Ilnn, IlnnConfig, Reference};

use crate::error::Result;
use crate::ilnn_setup::build_ilnn;
use crate::loaded::LoadedExperiment;
use crate::registry::{BaselinesConfig, ControllerEntry, ControllerKind};
use crate::runnable::Runnable;
use crate::setup::Setup;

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

    fn build(&self, le: &LoadedExperiment, setup: &mut Setup) -> Result<Box<dyn Runnable>> {
        Ok(Box::new(build_ilnn(le, setup)?))
    }

    fn build_default(
        &self,
        reference: &Reference,
        _: ExactModel<'_>,
    ) -> std::result::Result<Box<dyn Runnable>, CoreError> {
        let dof = reference.dof;
        Ok(Box::new(Ilnn::new(IlnnConfig::default().validate(dof, dof)?, reference)?))
    }
}
