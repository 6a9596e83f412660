//! Desired trajectories as an experiment file describes them (`[reference]`): generators (rest to rest,
//! sin⁴ out and back, minimum jerk through waypoints, sinusoids) and CSV files, sampled into a [`Reference`].

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, CoreError};
use crate::problem::reference::Reference;

/// The most samples a generated reference may have (memory grows linearly with it).
pub const MAX_SAMPLES: usize = 50_000_000;

/// One sinusoid per joint: `a sin(2π f t + φ)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    /// Amplitude per joint, rad.
    pub amplitude: Vec<f64>,
    /// Frequency, Hz.
    pub frequency: f64,
    /// Phase per joint, rad. Default 0.
    #[serde(default)]
    pub phase: Vec<f64>,
}

/// How to generate a reference. Serialised as a table with a `kind` key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// `q_d(t) = offset + Σ a sin(2π f t + φ)`, analytically differentiated.
    Sinusoids {
        /// Duration, s.
        duration: f64,
        /// Constant offset per joint, rad.
        offset: Vec<f64>,
        /// The sinusoids.
        components: Vec<Sinusoid>,
    },
    /// Smooth rest-to-rest motion from `start` to `goal` in `duration`:
    /// `q_d = start + (goal − start) s(t/duration)` with `s(τ) = τ − sin(2πτ)/(2π)`, so velocity and
    /// acceleration are zero at both ends.
    RestToRest {
        /// Duration, s.
        duration: f64,
        /// Start posture, rad.
        start: Vec<f64>,
        /// Goal posture, rad.
        goal: Vec<f64>,
    },
    /// Out and back: `q_d = start + a sin⁴(π t / duration)`, at rest with zero acceleration at both ends.
    Sin4 {
        /// Duration, s.
        duration: f64,
        /// Start (and end) posture, rad.
        start: Vec<f64>,
        /// Peak excursion per joint, rad.
        amplitude: Vec<f64>,
    },
    /// Minimum-jerk (quintic) segments through waypoints, at rest at each waypoint.
    MinimumJerk {
        /// Waypoints, one posture per row, rad.
        waypoints: Vec<Vec<f64>>,
        /// Duration of each segment, s (one fewer than waypoints).
        durations: Vec<f64>,
    },
    /// Samples from a CSV file with a header row `q0, q1, ...` and optionally `qd0, qd1, ...`, one row
    /// per sample at the experiment's sample period. Missing velocities are taken by central differences.
    Csv {
        /// Path to the file (relative to the experiment file).
        path: String,
    },
}

impl ReferenceSpec {
    /// Number of joints the spec describes, where it says.
    fn dof(&self) -> Option<usize> {
        match self {
            ReferenceSpec::Sinusoids { offset, .. } => Some(offset.len()),
            ReferenceSpec::RestToRest { start, .. } | ReferenceSpec::Sin4 { start, .. } => Some(start.len()),
            ReferenceSpec::MinimumJerk { waypoints, .. } => waypoints.first().map(Vec::len),
            ReferenceSpec::Csv { .. } => None,
        }
    }

    /// Each field of one value per tracked coordinate against the plant's `n` (`what` each is: `"joint"` or
    /// `"task axis"`), in the order the file gives them, naming the first whose length differs with the plant's
    /// count (so that a `start` one value short is `start`'s error, not `goal`'s); `key` is the prefix.
    ///
    /// ```
    /// use ilnn_core::ReferenceSpec;
    /// let r = ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0; 6], goal: vec![0.1; 7] };
    /// let e = r.check_coordinates("reference", 7, "joint").unwrap_err();
    /// assert_eq!(e.key, "reference.start");
    /// assert_eq!(e.reason, "has 6 values, expected one per joint (7)");
    /// ```
    pub fn check_coordinates(&self, key: &str, n: usize, what: &str) -> Result<(), ConfigError> {
        let fields: Vec<(String, usize)> = match self {
            ReferenceSpec::Sinusoids { offset, components, .. } => std::iter::once(("offset".into(), offset.len()))
                .chain(components.iter().enumerate().flat_map(|(i, c)| {
                    let phase = (!c.phase.is_empty()).then(|| (format!("components[{i}].phase"), c.phase.len()));
                    std::iter::once((format!("components[{i}].amplitude"), c.amplitude.len())).chain(phase)
                }))
                .collect(),
            ReferenceSpec::RestToRest { start, goal, .. } => {
                vec![("start".into(), start.len()), ("goal".into(), goal.len())]
            }
            ReferenceSpec::Sin4 { start, amplitude, .. } => {
                vec![("start".into(), start.len()), ("amplitude".into(), amplitude.len())]
            }
            ReferenceSpec::MinimumJerk { waypoints, .. } => {
                waypoints.iter().enumerate().map(|(i, w)| (format!("waypoints[{i}]"), w.len())).collect()
            }
            ReferenceSpec::Csv { .. } => Vec::new(),
        };
        match fields.into_iter().find(|(_, len)| *len != n) {
            Some((name, len)) => Err(ConfigError::new(
                format!("{key}.{name}"),
                format!("has {len} value{}, expected one per {what} ({n})", if len == 1 { "" } else { "s" }),
            )),
            None => Ok(()),
        }
    }

    /// Check shapes and values; `key` is the config key prefix for messages.
    pub fn validate(&self, key: &str) -> Result<(), ConfigError> {
        let dof = self.dof();
        if dof == Some(0) {
            let field = match self {
                ReferenceSpec::Sinusoids { .. } => "offset",
                ReferenceSpec::MinimumJerk { .. } => "waypoints",
                _ => "start",
            };
            return Err(ConfigError::new(format!("{key}.{field}"), "needs at least one value (one per joint)"));
        }
        let c = KeyChecks { key, dof };
        match self {
            ReferenceSpec::Sinusoids { duration, offset, components } => {
                c.duration(*duration)?;
                c.finite("offset", offset)?;
                for s in components {
                    c.joint_values("components.amplitude", &s.amplitude)?;
                    if !s.phase.is_empty() {
                        c.joint_values("components.phase", &s.phase)?;
                    }
                    if !s.frequency.is_finite() {
                        return Err(ConfigError::new(format!("{key}.components.frequency"), "is not finite"));
                    }
                }
            }
            ReferenceSpec::RestToRest { duration, start, goal } => {
                c.duration(*duration)?;
                c.finite("start", start)?;
                c.joint_values("goal", goal)?;
            }
            ReferenceSpec::Sin4 { duration, start, amplitude } => {
                c.duration(*duration)?;
                c.finite("start", start)?;
                c.joint_values("amplitude", amplitude)?;
            }
            ReferenceSpec::MinimumJerk { waypoints, durations } => {
                if waypoints.len() < 2 || durations.len() + 1 != waypoints.len() {
                    return Err(ConfigError::new(
                        format!("{key}.durations"),
                        "needs at least 2 waypoints and exactly one duration per segment",
                    ));
                }
                for w in waypoints {
                    c.joint_values("waypoints", w)?;
                }
                for d in durations {
                    c.duration(*d)?;
                }
            }
            ReferenceSpec::Csv { path } => {
                if path.is_empty() {
                    return Err(ConfigError::new(format!("{key}.path"), "is empty"));
                }
            }
        }
        Ok(())
    }

    /// The number of samples the reference gives at `period` (a generated one; a CSV's are its rows): at
    /// least 2, at most [`MAX_SAMPLES`]; the error names the duration and the period.
    fn check_samples(&self, period: f64) -> Result<(), CoreError> {
        if !(period.is_finite() && period > 0.0) {
            return Err(CoreError::Reference("the sample period must be positive".into()));
        }
        let total: f64 = match self {
            ReferenceSpec::Sinusoids { duration, .. }
            | ReferenceSpec::RestToRest { duration, .. }
            | ReferenceSpec::Sin4 { duration, .. } => *duration,
            ReferenceSpec::MinimumJerk { durations, .. } => durations.iter().sum(),
            ReferenceSpec::Csv { .. } => return Ok(()),
        };
        if total / period > MAX_SAMPLES as f64 {
            return Err(CoreError::Config(ConfigError::new(
                "reference.duration",
                format!("gives {:.3e} samples at {period} s; at most {MAX_SAMPLES}", total / period),
            )));
        }
        if (total / period).round() < 2.0 {
            let key = if matches!(self, ReferenceSpec::MinimumJerk { .. }) {
                "reference.durations"
            } else {
                "reference.duration"
            };
            return Err(CoreError::Config(ConfigError::new(
                key,
                format!(
                    "{total:?} s gives fewer than 2 samples at `plant.control_period` = {period:?} s; give a longer \
                     duration or a shorter period"
                ),
            )));
        }
        Ok(())
    }

    /// Sample the reference at period `period`. `base_dir` resolves relative CSV paths.
    pub fn build(&self, period: f64, base_dir: &Path) -> Result<Reference, CoreError> {
        self.validate("reference")?;
        self.check_samples(period)?;
        let steps = |duration: f64| (duration / period).round() as usize;
        let r = match self {
            ReferenceSpec::Sinusoids { duration, offset, components } => {
                let dof = offset.len();
                sample(period, dof, steps(*duration), |t, q, qd| {
                    q.copy_from_slice(offset);
                    qd.fill(0.0);
                    for c in components {
                        let w = 2.0 * std::f64::consts::PI * c.frequency;
                        for j in 0..dof {
                            let ph = c.phase.get(j).copied().unwrap_or(0.0);
                            q[j] += c.amplitude[j] * (w * t + ph).sin();
                            qd[j] += c.amplitude[j] * w * (w * t + ph).cos();
                        }
                    }
                })
            }
            ReferenceSpec::RestToRest { duration, start, goal } => {
                let dof = start.len();
                let two_pi = 2.0 * std::f64::consts::PI;
                sample(period, dof, steps(*duration), |t, q, qd| {
                    let tau = (t / duration).clamp(0.0, 1.0);
                    let s = tau - (two_pi * tau).sin() / two_pi;
                    let ds = (1.0 - (two_pi * tau).cos()) / duration;
                    for j in 0..dof {
                        q[j] = start[j] + (goal[j] - start[j]) * s;
                        qd[j] = (goal[j] - start[j]) * ds;
                    }
                })
            }
            ReferenceSpec::Sin4 { duration, start, amplitude } => {
                let dof = start.len();
                let w = std::f64::consts::PI / duration;
                sample(period, dof, steps(*duration), |t, q, qd| {
                    let (s, c) = (w * t).sin_cos();
                    for j in 0..dof {
                        q[j] = start[j] + amplitude[j] * s.powi(4);
                        qd[j] = amplitude[j] * 4.0 * s.powi(3) * c * w;
                    }
                })
            }
            ReferenceSpec::MinimumJerk { waypoints, durations } => {
                let dof = waypoints[0].len();
                let total: f64 = durations.iter().sum();
                sample(period, dof, steps(total), |t, q, qd| {
                    let (seg, s, ds) = minimum_jerk_phase(durations, t);
                    for j in 0..dof {
                        let (a, b) = (waypoints[seg][j], waypoints[seg + 1][j]);
                        q[j] = a + (b - a) * s;
                        qd[j] = (b - a) * ds;
                    }
                })
            }
            ReferenceSpec::Csv { path } => return load_csv(&base_dir.join(path), period),
        };
        r.validate()?;
        Ok(r)
    }
}

fn sample(period: f64, dof: usize, n: usize, mut f: impl FnMut(f64, &mut [f64], &mut [f64])) -> Reference {
    let n = n.max(1);
    let mut q = vec![0.0; (n + 1) * dof];
    let mut qd = vec![0.0; (n + 1) * dof];
    for k in 0..=n {
        let t = k as f64 * period;
        f(t, &mut q[k * dof..(k + 1) * dof], &mut qd[k * dof..(k + 1) * dof]);
    }
    Reference { period, tracked: dof, q, qd }
}

/// Load a reference from CSV: header `q0..q{dof-1}` and optionally `qd0..qd{dof-1}`.
pub fn load_csv(path: &Path, period: f64) -> Result<Reference, CoreError> {
    let err = |m: String| CoreError::Reference(format!("{}: {m}", path.display()));
    let mut rdr = csv::Reader::from_path(path).map_err(|e| err(e.to_string()))?;
    let header = rdr.headers().map_err(|e| err(e.to_string()))?.clone();
    let col = |name: &str| header.iter().position(|h| h.trim() == name);
    let dof = (0..).take_while(|j| col(&format!("q{j}")).is_some()).count();
    if dof == 0 {
        return Err(err("the header needs columns q0, q1, ... (and optionally qd0, qd1, ...)".into()));
    }
    let qcols: Vec<usize> = (0..dof).map(|j| col(&format!("q{j}")).unwrap()).collect();
    let vcols: Option<Vec<usize>> = (0..dof).map(|j| col(&format!("qd{j}"))).collect();
    let (mut q, mut qd) = (Vec::new(), Vec::new());
    for (row, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| err(e.to_string()))?;
        let get = |c: usize| -> Result<f64, CoreError> {
            rec.get(c)
                .and_then(|s| s.trim().parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(format!("row {}: column {} is not a finite number", row + 2, header[c].trim())))
        };
        for &c in &qcols {
            q.push(get(c)?);
        }
        if let Some(v) = &vcols {
            for &c in v {
                qd.push(get(c)?);
            }
        }
    }
    if vcols.is_some() {
        let r = Reference { period, tracked: dof, q, qd };
        r.validate().map_err(|e| err(e.to_string()))?;
        Ok(r)
    } else {
        Reference::from_positions(period, dof, q).map_err(|e| err(e.to_string()))
    }
}

/// Where a minimum-jerk path through segments of `durations` (s) is at time `t`: the segment, the
/// profile `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵` of `τ = (t − t_seg)/d_seg ∈ [0, 1]`, and its rate `ṡ` (1/s).
pub(crate) fn minimum_jerk_phase(durations: &[f64], t: f64) -> (usize, f64, f64) {
    let mut t0 = 0.0;
    let mut seg = durations.len() - 1;
    for (i, d) in durations.iter().enumerate() {
        if t < t0 + d || i == durations.len() - 1 {
            seg = i;
            break;
        }
        t0 += d;
    }
    let d = durations[seg];
    let tau = ((t - t0) / d).clamp(0.0, 1.0);
    let s = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    let ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / d;
    (seg, s, ds)
}

/// The value checks of [`ReferenceSpec::validate`], each error naming a key under `key`; `dof` values per
/// joint.
struct KeyChecks<'a> {
    key: &'a str,
    dof: Option<usize>,
}

impl KeyChecks<'_> {
    /// Every value of `name` finite.
    fn finite(&self, name: &str, v: &[f64]) -> Result<(), ConfigError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(ConfigError::new(format!("{}.{name}", self.key), "contains NaN or infinity"))
        }
    }

    /// A positive, finite duration (s).
    fn duration(&self, d: f64) -> Result<(), ConfigError> {
        if d.is_finite() && d > 0.0 {
            Ok(())
        } else {
            Err(ConfigError::new(format!("{}.duration", self.key), "must be a positive number of seconds"))
        }
    }

    /// One value of `name` per joint, each finite.
    fn joint_values(&self, name: &str, v: &[f64]) -> Result<(), ConfigError> {
        if Some(v.len()) != self.dof {
            return Err(ConfigError::new(
                format!("{}.{name}", self.key),
                format!("has {} values, expected one per joint ({})", v.len(), self.dof.unwrap_or(0)),
            ));
        }
        self.finite(name, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numeric_velocity_matches(r: &Reference) {
        for k in 1..r.intervals() {
            for j in 0..r.tracked {
                let fd = (r.q_at(k + 1)[j] - r.q_at(k - 1)[j]) / (2.0 * r.period);
                assert!((fd - r.qd_at(k)[j]).abs() < 1e-4, "k={k} j={j}: {fd} vs {}", r.qd_at(k)[j]);
            }
        }
    }

    #[test]
    fn rest_to_rest_is_at_rest_at_both_ends() {
        let spec = ReferenceSpec::RestToRest { duration: 2.0, start: vec![0.0, 0.5], goal: vec![1.0, -0.5] };
        let r = spec.build(1e-3, Path::new(".")).unwrap();
        assert_eq!(r.intervals(), 2000);
        assert_eq!(r.q_at(0), &[0.0, 0.5]);
        assert!((r.q_at(2000)[0] - 1.0).abs() < 1e-12 && (r.q_at(2000)[1] + 0.5).abs() < 1e-12);
        assert!(r.qd_at(0).iter().chain(r.qd_at(2000)).all(|v| v.abs() < 1e-12));
        // Acceleration ≈ 0 at the ends: the first velocity step is O(T²).
        assert!(r.qd_at(1)[0].abs() < 1e-4);
        numeric_velocity_matches(&r);
    }

    /// A period as long as the reference (or a reference as short as a period) is refused naming both keys,
    /// before anything is sampled: the fuzzed `control_period = 4.6e191` and `duration = 3.4e-260`.
    #[test]
    fn a_reference_of_fewer_than_two_samples_names_its_duration_and_the_period() {
        let spec = |duration| ReferenceSpec::RestToRest { duration, start: vec![0.0], goal: vec![1.0] };
        for (duration, period) in [(2.0, 4.649623701091098e191), (3.42870021341527e-260, 1e-3), (2.0, 1.5)] {
            let e = spec(duration).build(period, Path::new(".")).unwrap_err().to_string();
            assert!(e.contains("reference.duration") && e.contains("plant.control_period"), "{e}");
        }
        assert_eq!(spec(2.0).build(1.0, Path::new(".")).unwrap().intervals(), 2);
    }

    #[test]
    fn generators_have_consistent_velocities() {
        let specs = [
            ReferenceSpec::Sin4 { duration: 1.0, start: vec![0.1], amplitude: vec![0.7] },
            ReferenceSpec::Sinusoids {
                duration: 1.0,
                offset: vec![0.2, 0.0],
                components: vec![Sinusoid { amplitude: vec![0.3, 0.1], frequency: 1.5, phase: vec![] }],
            },
            ReferenceSpec::MinimumJerk { waypoints: vec![vec![0.0], vec![1.0], vec![0.5]], durations: vec![0.5, 0.7] },
        ];
        for s in specs {
            let r = s.build(1e-3, Path::new(".")).unwrap();
            numeric_velocity_matches(&r);
        }
    }

    #[test]
    fn minimum_jerk_passes_waypoints_at_rest() {
        let spec =
            ReferenceSpec::MinimumJerk { waypoints: vec![vec![0.0], vec![1.0], vec![0.5]], durations: vec![0.5, 0.5] };
        let r = spec.build(1e-3, Path::new(".")).unwrap();
        assert!((r.q_at(500)[0] - 1.0).abs() < 1e-12);
        assert!(r.qd_at(500)[0].abs() < 1e-9);
        assert!((r.q_at(1000)[0] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn csv_round_trip_and_bad_values() {
        let dir = std::env::temp_dir().join(format!("ilnn-ref-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good.csv");
        std::fs::write(&good, "q0,q1\n0,0\n0.001,0.002\n0.004,0.008\n").unwrap();
        let r = load_csv(&good, 0.001).unwrap();
        assert_eq!(r.tracked, 2);
        assert_eq!(r.intervals(), 2);
        assert!((r.qd_at(1)[0] - 2.0).abs() < 1e-12); // (0.004 − 0) / 0.002
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, "q0\n0\nnan\n").unwrap();
        let e = load_csv(&bad, 0.001).unwrap_err().to_string();
        assert!(e.contains("row 3") && e.contains("q0"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn mismatched_joint_counts_name_the_key() {
        let spec = ReferenceSpec::RestToRest { duration: 1.0, start: vec![0.0, 0.0], goal: vec![1.0] };
        let e = spec.validate("reference").unwrap_err();
        assert_eq!(e.key, "reference.goal");
    }
}
