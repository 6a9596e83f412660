//! What an experiment gives, as typed `Option`s read by serde from its TOML table: the ILNN's gains, whether
//! it names a nominal and a projection band, and the keys of each `[baselines.*]` section. Everything not
//! given is derived from the model and the sample period.

use std::collections::{BTreeMap, BTreeSet};

use ilnn_core::GainOverrides;
use serde::Deserialize;

use crate::error::{Result, input};

/// What an experiment gives.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Given {
    /// The ILNN gains given (`Some`, as written); the others are chosen (`ilnn_core::analysis::auto_gains`).
    pub gains: GainOverrides,
    /// Whether `controller.nominal` is given (otherwise the model's input matrix along the path).
    pub nominal: bool,
    /// Whether `controller.sv_band` is given (otherwise it is set around the nominal's singular values).
    pub sv_band: bool,
    /// The keys each `[baselines.<section>]` gives, by section (the feedback gains not given are derived,
    /// `baseline_setup`).
    pub baselines: BTreeMap<String, BTreeSet<String>>,
}

impl Given {
    /// What the experiment table `table` gives (after `--set` and the presets are applied).
    ///
    /// ```
    /// use ilnn_experiment::Given;
    /// let table: toml::Table = toml::from_str(
    ///     "[controller]\ngamma = 60\nformulation = { kind = \"composite\", kp = [100, 200] }\n[baselines.pd]\nkp = [5]",
    /// ).unwrap();
    /// let g = Given::of_table(&table).unwrap();
    /// assert_eq!((&g.gains.gamma, &g.gains.kp), (&Some(vec![60.0]), &Some(vec![100.0, 200.0])));
    /// assert!(g.gains.lambda.is_none() && !g.nominal && !g.sv_band);
    /// assert!(g.baseline("pd", "kp") && !g.baseline("pd", "kd"));
    /// ```
    pub fn of_table(table: &toml::Table) -> Result<Self> {
        let view: FileView = toml::Value::Table(table.clone())
            .try_into()
            .map_err(|e: toml::de::Error| input!("the experiment's gains cannot be read: {}", e.message().trim()))?;
        let c = view.controller;
        let f = c.formulation;
        Ok(Given {
            gains: GainOverrides {
                lambda: f.lambda.map(PerCoordinate::into_vec),
                kp: f.kp.map(PerCoordinate::into_vec),
                kd: f.kd.map(PerCoordinate::into_vec),
                gamma: c.gamma.map(PerCoordinate::into_vec),
                gamma_f: c.gamma_f.map(PerCoordinate::into_vec),
            },
            nominal: c.nominal.is_some(),
            sv_band: c.sv_band.is_some(),
            baselines: view
                .baselines
                .into_iter()
                .filter_map(|(name, t)| match t {
                    toml::Value::Table(t) => Some((name, t.keys().cloned().collect())),
                    _ => None,
                })
                .collect(),
        })
    }

    /// Whether `[baselines.<section>]` gives `key`.
    pub fn baseline(&self, section: &str, key: &str) -> bool {
        self.baselines.get(section).is_some_and(|keys| keys.contains(key))
    }
}

/// The parts of an experiment file that tell what is given (every other key is ignored here; the file's
/// own parse checks them).
#[derive(Deserialize, Default)]
#[serde(default)]
struct FileView {
    controller: ControllerView,
    baselines: BTreeMap<String, toml::Value>,
}

/// `[controller]`'s gains, nominal and projection band.
#[derive(Deserialize, Default)]
#[serde(default)]
struct ControllerView {
    formulation: FormulationView,
    gamma: Option<PerCoordinate>,
    gamma_f: Option<PerCoordinate>,
    nominal: Option<serde::de::IgnoredAny>,
    sv_band: Option<serde::de::IgnoredAny>,
}

/// `[controller.formulation]`'s feedback gains.
#[derive(Deserialize, Default)]
#[serde(default)]
struct FormulationView {
    lambda: Option<PerCoordinate>,
    kp: Option<PerCoordinate>,
    kd: Option<PerCoordinate>,
}

/// A gain as written: one value for every coordinate, or one per coordinate.
#[derive(Deserialize)]
#[serde(untagged)]
enum PerCoordinate {
    One(f64),
    Many(Vec<f64>),
}

impl PerCoordinate {
    fn into_vec(self) -> Vec<f64> {
        match self {
            PerCoordinate::One(v) => vec![v],
            PerCoordinate::Many(v) => v,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::table_edits::apply_override;
    use ilnn_core::GAIN_KEYS;

    /// Each gain's key, set with `--set`, makes that gain (and only that one) given: the serde view and the
    /// keys of messages name the same paths.
    #[test]
    fn each_gain_key_is_read_as_that_gain() {
        for (key, _) in GAIN_KEYS.entries() {
            let mut table = toml::Table::new();
            apply_override(&mut table, &format!("{key}=[3, 4]")).unwrap();
            let g = Given::of_table(&table).unwrap();
            let given: Vec<_> = g.gains.entries().into_iter().filter(|(_, v)| v.is_some()).collect();
            assert_eq!(given, vec![(key, Some(vec![3.0, 4.0]))], "{key}");
        }
    }

    #[test]
    fn integers_and_single_values_are_gains() {
        let table: toml::Table = toml::from_str("[controller]\ngamma_f = 7\nsv_band = [0.1, 10]").unwrap();
        let g = Given::of_table(&table).unwrap();
        assert_eq!(g.gains.gamma_f, Some(vec![7.0]));
        assert!(g.sv_band && !g.nominal && g.baselines.is_empty());
    }
}
