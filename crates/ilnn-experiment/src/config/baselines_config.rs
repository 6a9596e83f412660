//! `[baselines.*]` of an experiment file: the built-in baselines' typed sections, and those of baselines
//! registered from other crates as TOML. The one list of built-in baselines is here
//! ([`builtin_baselines`]): a new one is its file in `ilnn_baselines` plus one line in it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::kind::ControllerKind;

/// The built-in baselines, one line each (`CONSTANT, section: type;`: its [`ControllerKind`] constant, its
/// section of `[baselines]`, its [`ilnn_core::Baseline`]), handed to `$callback`: this file declares their
/// sections with it, `builtin.rs` their registry entries.
macro_rules! builtin_baselines {
    ($callback:ident) => {
        $callback! {
            /// Adaptive RBF neural-network control.
            RBF, rbf: ilnn_baselines::Rbf;
            /// PD feedback.
            PD, pd: ilnn_baselines::Pd;
            /// PD-type iterative learning control.
            PD_ILC, pd_ilc: ilnn_baselines::PdIlc;
            /// Computed torque with the simulator's exact model.
            CT, ct: ilnn_baselines::ComputedTorque;
            /// Operational-space control with the simulator's exact model (joints or a task frame).
            OSC, osc: ilnn_baselines::Osc;
            /// PD feedback through the transposed Jacobian (joints or a task frame).
            TASK_PD, task_pd: ilnn_baselines::TaskPd;
            /// Norm-optimal ILC on the lifted trial.
            NOILC, noilc: ilnn_baselines::NormOptimalIlc;
            /// Gradient ILC on the lifted trial.
            GRADIENT_ILC, gradient_ilc: ilnn_baselines::GradientIlc;
            /// Q-filtered model-inversion ILC.
            INVERSION_ILC, inversion_ilc: ilnn_baselines::InversionIlc;
            /// Model-free gradient ILC (the adjoint measured by a probe trial).
            MODEL_FREE_ILC, model_free_ilc: ilnn_baselines::ModelFreeIlc;
        }
    };
}
pub(crate) use builtin_baselines;

macro_rules! declare_sections {
    ($( $(#[$doc:meta])* $konst:ident, $section:ident: $ty:ty; )*) => {
        /// Settings of the baselines (`[baselines.*]` of an experiment file), one section per baseline: the
        /// built-in ones typed, those of registered controllers of other crates as TOML (`other`, read by
        /// their entries).
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
        #[serde(default)]
        pub struct BaselinesConfig {
            $( $(#[$doc])* pub $section: <$ty as ilnn_core::Baseline>::Config, )*
            /// The sections of baselines registered from other crates, by section name.
            #[serde(flatten)]
            pub other: BTreeMap<String, toml::Value>,
        }

        impl ControllerKind {
            $( $(#[$doc])* pub const $konst: ControllerKind = ControllerKind::named(<$ty as ilnn_core::Baseline>::NAME); )*
        }
    };
}

builtin_baselines!(declare_sections);
