//! The deadzone on the learning error, paper eq. (3):
//!
//! ```text
//! e_Δ = e − ε ⊙ sat(e ⊘ ε)      (componentwise)
//! ```
//!
//! zero inside `|e_j| ≤ ε_j`, `e_j − ε_j` above the band and `e_j + ε_j` below it. Learning stops inside the
//! band, which keeps the weights bounded under approximation error; the final error cannot be below `ε`.

/// `e_Δ` for one component with width `eps ≥ 0`.
#[inline]
pub fn deadzone_scalar(e: f64, eps: f64) -> f64 {
    if e > eps {
        e - eps
    } else if e < -eps {
        e + eps
    } else {
        0.0
    }
}

/// `out = e − ε ⊙ sat(e ⊘ ε)`, componentwise.
#[inline]
pub fn deadzone(e: &[f64], eps: &[f64], out: &mut [f64]) {
    for ((o, &e), &w) in out.iter_mut().zip(e).zip(eps) {
        *o = deadzone_scalar(e, w);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        let mut out = [0.0; 5];
        deadzone(&[0.5, -0.5, 2.0, -3.0, 0.0], &[1.0, 0.4, 1.5, 1.0, 0.0], &mut out);
        assert_eq!(out, [0.0, -0.09999999999999998, 0.5, -2.0, 0.0]);
    }

    #[test]
    fn zero_width_passes_the_error_through() {
        for e in [-1.0, 0.0, 1e-9, 3.5] {
            assert_eq!(deadzone_scalar(e, 0.0), e);
        }
    }
}
