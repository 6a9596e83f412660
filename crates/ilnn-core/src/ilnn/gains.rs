//! The ILNN's five gains as one named value: `Λ`, `K_p`, `K_d` (the composite formulation's feedback) and
//! `Γ`, `Γ_f` (the learning gains), each one value per tracked coordinate.
//!
//! [`Gains`] is the one shape the gains take everywhere: the config's values ([`Gains::of_config`],
//! [`Gains::write_into`]), the user's choice of which to give ([`GainOverrides`] = `Gains<Option<_>>`), the
//! automatic choice ([`crate::GainChoice::gains`]) and the refusal of given gains that break the margin
//! (each named by its key, [`GAIN_KEYS`]).

use serde::{Deserialize, Serialize};

use crate::ilnn::{Formulation, IlnnConfig};

/// The ILNN's five gains (`T` = `Vec<f64>`, one value per tracked coordinate, unless said otherwise).
///
/// ```
/// use ilnn_core::ilnn::gains::{GAIN_KEYS, GainOverrides, Gains};
/// use ilnn_core::IlnnConfig;
/// // The config's defaults, the composite formulation's Λ = 20, K_p = 400, K_d = 40 and Γ = Γ_f = 150.
/// let g = Gains::of_config(&IlnnConfig::default()).unwrap();
/// assert_eq!((g.kp[0], g.gamma[0]), (400.0, 150.0));
/// // Given gains: only K_p; the other four are chosen, and named by their keys.
/// let given = GainOverrides { kp: Some(vec![100.0]), ..Default::default() };
/// assert_eq!(given.chosen_keys().len(), 4);
/// assert_eq!(GAIN_KEYS.kp, "controller.formulation.kp");
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Gains<T = Vec<f64>> {
    /// `Λ` (`controller.formulation.lambda`), 1/s.
    pub lambda: T,
    /// `K_p` (`controller.formulation.kp`), 1/s².
    pub kp: T,
    /// `K_d` (`controller.formulation.kd`), 1/s.
    pub kd: T,
    /// `Γ` (`controller.gamma`), 1/s per trial.
    pub gamma: T,
    /// `Γ_f` (`controller.gamma_f`).
    pub gamma_f: T,
}

/// Gains the user set (`Some`, as written: one value or one per tracked coordinate) and those to choose
/// (`None`).
pub type GainOverrides = Gains<Option<Vec<f64>>>;

/// Each gain's key in an experiment file: the one place these paths are written.
pub const GAIN_KEYS: Gains<&str> = Gains {
    lambda: "controller.formulation.lambda",
    kp: "controller.formulation.kp",
    kd: "controller.formulation.kd",
    gamma: "controller.gamma",
    gamma_f: "controller.gamma_f",
};

impl<T> Gains<T> {
    /// The gains in the order `(Λ, K_p, K_d, Γ, Γ_f)`, each with its key.
    pub fn entries(self) -> [(&'static str, T); 5] {
        let k = GAIN_KEYS;
        [(k.lambda, self.lambda), (k.kp, self.kp), (k.kd, self.kd), (k.gamma, self.gamma), (k.gamma_f, self.gamma_f)]
    }

    /// Each gain mapped by `f`, which gets its key and its value.
    pub fn map<U>(self, mut f: impl FnMut(&'static str, T) -> U) -> Gains<U> {
        let k = GAIN_KEYS;
        Gains {
            lambda: f(k.lambda, self.lambda),
            kp: f(k.kp, self.kp),
            kd: f(k.kd, self.kd),
            gamma: f(k.gamma, self.gamma),
            gamma_f: f(k.gamma_f, self.gamma_f),
        }
    }

    /// Borrowed gains.
    pub fn as_ref(&self) -> Gains<&T> {
        Gains { lambda: &self.lambda, kp: &self.kp, kd: &self.kd, gamma: &self.gamma, gamma_f: &self.gamma_f }
    }

    /// The pairs of two gain sets.
    pub fn zip<U>(self, other: Gains<U>) -> Gains<(T, U)> {
        Gains {
            lambda: (self.lambda, other.lambda),
            kp: (self.kp, other.kp),
            kd: (self.kd, other.kd),
            gamma: (self.gamma, other.gamma),
            gamma_f: (self.gamma_f, other.gamma_f),
        }
    }
}

impl GainOverrides {
    /// Which gains are given.
    pub fn given(&self) -> Gains<bool> {
        self.as_ref().map(|_, g| g.is_some())
    }

    /// The keys of the gains to choose (those not given).
    pub fn chosen_keys(&self) -> Vec<String> {
        self.given().entries().iter().filter(|(_, g)| !g).map(|(k, _)| k.to_string()).collect()
    }

    /// Whether every gain was given (nothing to choose).
    pub fn all_given(&self) -> bool {
        self.given().entries().iter().all(|(_, g)| *g)
    }

    /// Whether some gain was given.
    pub fn any_given(&self) -> bool {
        self.given().entries().iter().any(|(_, g)| *g)
    }
}

impl Gains {
    /// The gains of a config with the composite formulation (`None` for the literal one, which has no
    /// `Λ`, `K_p`, `K_d`).
    pub fn of_config(cfg: &IlnnConfig) -> Option<Self> {
        let Formulation::Composite { lambda, kp, kd } = &cfg.formulation else { return None };
        Some(Gains {
            lambda: lambda.clone(),
            kp: kp.clone(),
            kd: kd.clone(),
            gamma: cfg.gamma.clone(),
            gamma_f: cfg.gamma_f.clone(),
        })
    }

    /// Write the gains into `cfg` (`Λ`, `K_p`, `K_d` only when its formulation is composite).
    pub fn write_into(&self, cfg: &mut IlnnConfig) {
        if let Formulation::Composite { lambda, kp, kd } = &mut cfg.formulation {
            lambda.clone_from(&self.lambda);
            kp.clone_from(&self.kp);
            kd.clone_from(&self.kd);
        }
        cfg.gamma.clone_from(&self.gamma);
        cfg.gamma_f.clone_from(&self.gamma_f);
    }
}
