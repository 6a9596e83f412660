//! The tuning grid of `ilnn suite --tune`: each controller's documented main knobs, each over a small stated
//! set of values, the full product of a controller's knobs searched on every arm. A knob either scales the
//! values the controller runs with on that arm (its derived gains included: the ILNN's bandwidth `ω` scales
//! `Λ`, `K_d`, `Γ`, `Γ_f` by `s` and `K_p` by `s²`) or sets a key outright (norm-optimal ILC's `ρ`, the
//! gradient steps). The point with every knob at its default is the suite's default cell; the tuned row of a
//! controller on an arm is the point with the lowest final error (ties: the default, then the grid's order).
//!
//! The grid, as docs/baselines.md states it:
//!
//! | controller | knob | values |
//! |---|---|---|
//! | `ilnn` | `omega` (`Λ, K_d, Γ, Γ_f × s`, `K_p × s²`) × `ratio` (`Γ, Γ_f × r`) | `s, r ∈ {0.5, 1, 2}` |
//! | `rbf` | `gamma` × `width` | `× {0.1, 1, 10}` × `× {0.5, 1, 2}` |
//! | `pd`, `ct`, `osc`, `task-pd` | `bandwidth` (`kp × s²`, `kd × s`) | `s ∈ {0.5, 1, 2}` |
//! | `pd-ilc` | `learn` (`learn_p`, `learn_d × g`) | `g ∈ {0.25, 0.5, 1, 2}` |
//! | `noilc` | `rho` | `{1e-8, 1e-6, 1e-4, 1e-2 (default), 1}` |
//! | `gradient-ilc`, `model-free-ilc` | `step` | `{0.5, 1 (default), 1.5, 1.9}` |
//! | `inversion-ilc` | `q_cutoff` | `× {0.5, 1, 2, 4}` |

use serde::{Deserialize, Serialize};

use crate::api::experiment::{BuiltController, Experiment};
use crate::error::{Result, input};

/// How a knob acts on the settings a controller runs with.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Action {
    /// Multiply each key's value (every element of a per-joint list) by `v^power`.
    Scale(&'static [(&'static str, i32)]),
    /// Set the key to `v`.
    Set(&'static str),
}

/// One knob of a controller: its name, what it does, and its values (the default's included: factor 1, or
/// the key's default value).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Knob {
    name: &'static str,
    action: Action,
    values: &'static [f64],
    /// The value that leaves the setting as it is.
    default: f64,
}

const ILNN: &[Knob] = &[
    Knob {
        name: "omega",
        action: Action::Scale(&[
            ("controller.formulation.lambda", 1),
            ("controller.formulation.kp", 2),
            ("controller.formulation.kd", 1),
            ("controller.gamma", 1),
            ("controller.gamma_f", 1),
        ]),
        values: &[0.5, 1.0, 2.0],
        default: 1.0,
    },
    Knob {
        name: "ratio",
        action: Action::Scale(&[("controller.gamma", 1), ("controller.gamma_f", 1)]),
        values: &[0.5, 1.0, 2.0],
        default: 1.0,
    },
];

const RBF: &[Knob] = &[
    Knob { name: "gamma", action: Action::Scale(&[("gamma", 1)]), values: &[0.1, 1.0, 10.0], default: 1.0 },
    Knob { name: "width", action: Action::Scale(&[("width", 1)]), values: &[0.5, 1.0, 2.0], default: 1.0 },
];

const BANDWIDTH: &[Knob] = &[Knob {
    name: "bandwidth",
    action: Action::Scale(&[("kp", 2), ("kd", 1)]),
    values: &[0.5, 1.0, 2.0],
    default: 1.0,
}];

const PD_ILC: &[Knob] = &[Knob {
    name: "learn",
    action: Action::Scale(&[("learn_p", 1), ("learn_d", 1)]),
    values: &[0.25, 0.5, 1.0, 2.0],
    default: 1.0,
}];

const NOILC: &[Knob] =
    &[Knob { name: "rho", action: Action::Set("rho"), values: &[1e-8, 1e-6, 1e-4, 1e-2, 1.0], default: 1e-2 }];

const STEP: &[Knob] =
    &[Knob { name: "step", action: Action::Set("step"), values: &[0.5, 1.0, 1.5, 1.9], default: 1.0 }];

const INVERSION: &[Knob] = &[Knob {
    name: "q_cutoff",
    action: Action::Scale(&[("q_cutoff", 1)]),
    values: &[0.5, 1.0, 2.0, 4.0],
    default: 1.0,
}];

/// The knobs of controller `name` (none for a controller that is not tuned: a user's own).
fn knobs(name: &str) -> &'static [Knob] {
    match name {
        "ilnn" => ILNN,
        "rbf" => RBF,
        "pd" | "ct" | "osc" | "task-pd" => BANDWIDTH,
        "pd-ilc" => PD_ILC,
        "noilc" => NOILC,
        "gradient-ilc" | "model-free-ilc" => STEP,
        "inversion-ilc" => INVERSION,
        _ => &[],
    }
}

/// One point of a controller's grid other than the default: each knob's value, by name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TunePoint {
    /// The knobs and their values, in the grid's order (`[["omega", 0.5], ["ratio", 2.0]]`).
    pub knobs: Vec<(String, f64)>,
}

impl TunePoint {
    /// The point as a short name, also its cell's folder name: `omega=0.5,ratio=2.0`.
    pub fn label(&self) -> String {
        self.knobs.iter().map(|(k, v)| format!("{k}={v:?}")).collect::<Vec<_>>().join(",")
    }
}

/// The knobs of a point of controller `name`'s grid, given by its label, whose value is the smallest or
/// the largest of the knob's values (not its default): where the best setting may lie beyond the grid.
///
/// ```
/// use ilnn_experiment::tune_edges;
/// assert_eq!(tune_edges("pd", "bandwidth=2.0"), ["bandwidth"]);
/// assert!(tune_edges("noilc", "rho=1e-6").is_empty());
/// assert_eq!(tune_edges("ilnn", "omega=2.0,ratio=1.0"), ["omega"]);
/// ```
pub fn tune_edges(name: &str, label: &str) -> Vec<&'static str> {
    let mut out = Vec::new();
    for part in label.split(',') {
        let Some((k, v)) = part.split_once('=') else { continue };
        let (Some(knob), Ok(v)) = (knobs(name).iter().find(|x| x.name == k), v.parse::<f64>()) else { continue };
        let (lo, hi) = knob.values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        if v != knob.default && (v == lo || v == hi) {
            out.push(knob.name);
        }
    }
    out
}

/// Every point of controller `name`'s grid but the default, in order (the last knob varying fastest).
///
/// ```
/// use ilnn_experiment::tune_grid;
/// let grid = tune_grid("ilnn");
/// assert_eq!(grid.len(), 8);
/// assert_eq!(grid[0].label(), "omega=0.5,ratio=0.5");
/// assert_eq!(tune_grid("noilc")[0].label(), "rho=1e-8");
/// assert_eq!(tune_grid("noilc").len(), 4);
/// assert!(tune_grid("my-own").is_empty());
/// ```
pub fn tune_grid(name: &str) -> Vec<TunePoint> {
    let ks = knobs(name);
    let mut points = vec![Vec::<(String, f64)>::new()];
    for k in ks {
        points = points
            .into_iter()
            .flat_map(|p| {
                k.values.iter().map(move |&v| {
                    let mut q = p.clone();
                    q.push((k.name.to_string(), v));
                    q
                })
            })
            .collect();
    }
    let is_default = |p: &[(String, f64)]| p.iter().zip(ks).all(|((_, v), k)| *v == k.default);
    points.into_iter().filter(|p| !ks.is_empty() && !is_default(p)).map(|knobs| TunePoint { knobs }).collect()
}

/// The `--set` overrides of point `point` of controller `name` on experiment `exp`: each scaled key from the
/// value the controller runs with there (built once to find it: the derived gains), each set key as given.
pub fn tune_overrides(exp: &Experiment, name: &str, point: &TunePoint) -> Result<Vec<String>> {
    let kind = exp.registry().parse(name).map_err(|m| input!("{m}"))?;
    let section = exp.registry().get(kind).and_then(|e| e.section()).map(str::to_string);
    let mut built: Option<BuiltController> = None;
    let mut out = Vec::new();
    for (knob_name, v) in &point.knobs {
        let knob = knobs(name)
            .iter()
            .find(|k| k.name == knob_name)
            .ok_or_else(|| input!("`{name}` has no tuning knob `{knob_name}`"))?;
        let full = |key: &str| match &section {
            Some(s) => format!("baselines.{s}.{key}"),
            None => key.to_string(),
        };
        match knob.action {
            Action::Set(key) => out.push(format!("{}={v:?}", full(key))),
            Action::Scale(keys) => {
                if built.is_none() {
                    built = Some(exp.build_controller(kind)?);
                }
                let b = built.as_ref().expect("built above");
                for (key, power) in keys {
                    let now = running_value(b, key)
                        .ok_or_else(|| input!("`{name}` runs without a value of `{}` to scale", full(key)))?;
                    let f = v.powi(*power);
                    out.push(format!("{}={}", full(key), toml_value(&now, f)));
                }
            }
        }
    }
    Ok(out)
}

/// The value of `key` the built controller runs with: the ILNN's gains from its gain choice, a baseline's
/// from its section as run.
fn running_value(b: &BuiltController, key: &str) -> Option<serde_json::Value> {
    if let Some(g) = &b.report.gains {
        let keys = ilnn_core::GAIN_KEYS;
        let gains = &g.gains;
        let pairs = [
            (keys.lambda, &gains.lambda),
            (keys.kp, &gains.kp),
            (keys.kd, &gains.kd),
            (keys.gamma, &gains.gamma),
            (keys.gamma_f, &gains.gamma_f),
        ];
        if let Some((_, v)) = pairs.iter().find(|(k, _)| *k == key) {
            return serde_json::to_value(v).ok();
        }
    }
    b.settings.as_ref()?.get(key).cloned().filter(|v| !v.is_null())
}

/// `value × factor` in TOML (a number, or a list of numbers), every number in Rust's shortest exact form.
fn toml_value(value: &serde_json::Value, factor: f64) -> String {
    match value {
        serde_json::Value::Array(items) => {
            let inner: Vec<String> = items.iter().map(|i| toml_value(i, factor)).collect();
            format!("[{}]", inner.join(", "))
        }
        v => format!("{:?}", v.as_f64().unwrap_or(f64::NAN) * factor),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_grid_leaves_out_its_default_and_is_the_stated_product() {
        let sizes: Vec<(&str, usize)> = [
            "ilnn",
            "rbf",
            "pd",
            "pd-ilc",
            "ct",
            "osc",
            "task-pd",
            "noilc",
            "gradient-ilc",
            "inversion-ilc",
            "model-free-ilc",
        ]
        .iter()
        .map(|n| (*n, tune_grid(n).len()))
        .collect();
        assert_eq!(
            sizes,
            [
                ("ilnn", 8),
                ("rbf", 8),
                ("pd", 2),
                ("pd-ilc", 3),
                ("ct", 2),
                ("osc", 2),
                ("task-pd", 2),
                ("noilc", 4),
                ("gradient-ilc", 3),
                ("inversion-ilc", 3),
                ("model-free-ilc", 3)
            ]
        );
        assert!(tune_grid("noilc").iter().all(|p| p.knobs[0].1 != 1e-2));
    }

    #[test]
    fn scaled_values_are_exact_toml() {
        let v = serde_json::json!([400.0, 20.5]);
        assert_eq!(toml_value(&v, 0.25), "[100.0, 5.125]");
        assert_eq!(toml_value(&serde_json::json!(20.0), 2.0), "40.0");
        assert_eq!(format!("{:?}", 1e-8), "1e-8");
        let parsed: toml::Value = toml::from_str(&format!("a = {:?}", 1e-8)).unwrap();
        assert_eq!(parsed["a"].as_float(), Some(1e-8));
    }
}
