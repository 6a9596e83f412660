//! Per-coordinate settings (gains, deadzone widths, limits): one value broadcast to every coordinate, or one
//! value per coordinate, each finite and of the required sign. The one check every config uses.

use crate::error::ConfigError;

/// The sign a per-coordinate setting must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// Any finite value.
    Any,
    /// `≥ 0` (gains).
    NonNegative,
    /// `> 0` (widths, scales).
    Positive,
}

/// `v` for `n` coordinates: one value broadcast, or exactly `n`; every value finite and of `sign`. The error
/// names `key`.
///
/// ```
/// use ilnn_core::coordinates::{Sign, per_coordinate};
/// assert_eq!(per_coordinate("pd.kp", &[2.0], 3, Sign::NonNegative).unwrap(), vec![2.0; 3]);
/// let e = per_coordinate("pd.kp", &[1.0, -1.0], 2, Sign::NonNegative).unwrap_err();
/// assert_eq!(e.to_string(), "invalid `pd.kp`: -1 (at index 1) must not be negative");
/// assert!(per_coordinate("pd.kp", &[1.0, 2.0], 3, Sign::Any).is_err());
/// ```
pub fn per_coordinate(key: &str, v: &[f64], n: usize, sign: Sign) -> Result<Vec<f64>, ConfigError> {
    let out = match v.len() {
        1 => vec![v[0]; n],
        l if l == n => v.to_vec(),
        l => return Err(ConfigError::new(key, format!("has {l} values, expected 1 (broadcast) or {n}"))),
    };
    for (i, x) in out.iter().enumerate() {
        if !x.is_finite() {
            return Err(ConfigError::new(key, format!("the value at index {i} is not finite (NaN or infinity)")));
        }
        match sign {
            Sign::NonNegative if *x < 0.0 => {
                return Err(ConfigError::new(key, format!("{x} (at index {i}) must not be negative")));
            }
            Sign::Positive if *x <= 0.0 => {
                return Err(ConfigError::new(key, format!("{x} (at index {i}) must be positive")));
            }
            _ => {}
        }
    }
    Ok(out)
}

/// Deserialize a per-coordinate setting written as one number (the same for every coordinate, as
/// `kp = 150`) or as a list (`kp = [150, 120]`); serialized, it is always the list.
///
/// ```
/// #[derive(serde::Deserialize)]
/// struct Gains {
///     #[serde(deserialize_with = "ilnn_core::coordinates::one_or_many")]
///     kp: Vec<f64>,
/// }
/// let one: Gains = serde_json::from_str(r#"{"kp": 150}"#).unwrap();
/// let many: Gains = serde_json::from_str(r#"{"kp": [150, 120.5]}"#).unwrap();
/// assert_eq!((one.kp, many.kp), (vec![150.0], vec![150.0, 120.5]));
/// let e = serde_json::from_str::<Gains>(r#"{"kp": "high"}"#).err().unwrap().to_string();
/// assert!(e.contains("a number or a list of numbers"), "{e}");
/// ```
pub fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    struct OneOrMany;
    impl<'de> serde::de::Visitor<'de> for OneOrMany {
        type Value = Vec<f64>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("a number or a list of numbers")
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Vec<f64>, E> {
            Ok(vec![v])
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Vec<f64>, E> {
            Ok(vec![v as f64])
        }
        fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Vec<f64>, E> {
            Ok(vec![v as f64])
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Vec<f64>, A::Error> {
            let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0));
            while let Some(v) = seq.next_element::<f64>()? {
                out.push(v);
            }
            Ok(out)
        }
    }
    d.deserialize_any(OneOrMany)
}
