//! Property: the sample-rate margin returns a finite answer or an error for any loop matrix and gains, never
//! loops (every eigenvalue computation is bounded, `ilnn_core::bounded`), and never panics.

use ilnn_core::analysis::margin::{LoopGains, margin_on_grid, sample_rate_margin};
use ilnn_core::nalgebra::DMatrix;
use proptest::prelude::*;

/// Entries spanning many decades and both signs, with exact zeros and (rarely) non-finite values.
fn entry() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => (-1.0f64..1.0, -12i32..4).prop_map(|(m, e)| m * 10f64.powi(e)),
        1 => Just(0.0),
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(1e300)],
    ]
}

fn gains(n: usize) -> impl Strategy<Value = LoopGains> {
    let v = move || proptest::collection::vec(0.0f64..5000.0, n);
    (v(), v(), v(), v(), v(), 0usize..2, 0.5f64..1.0).prop_map(|(lambda, kp, kd, current, learning, lead, c)| {
        LoopGains { lambda, kp, kd, current, learning, lead, velocity_weight: c }
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn the_margin_is_finite_or_an_error(
        (n, a, g) in (1usize..8).prop_flat_map(|n| (Just(n), proptest::collection::vec(entry(), n * n), gains(n))),
        period in prop_oneof![Just(1e-3), Just(2e-2), 1e-4f64..0.05],
    ) {
        let a = DMatrix::from_row_slice(n, n, &a);
        match margin_on_grid(&a, period, &g, 64) {
            Ok(m) => prop_assert!(
                m.contraction.is_finite() && m.pole_radius.is_finite() && m.input_gain.is_finite(),
                "{m:?}"
            ),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

#[test]
fn a_wrong_shape_is_an_error_not_a_panic() {
    let g = LoopGains {
        lambda: vec![1.0],
        kp: vec![1.0],
        kd: vec![1.0],
        current: vec![1.0],
        learning: vec![1.0],
        lead: 1,
        velocity_weight: 0.5,
    };
    assert!(sample_rate_margin(&DMatrix::zeros(2, 3), 1e-3, &g).is_err());
    assert!(sample_rate_margin(&DMatrix::zeros(2, 2), 1e-3, &g).is_err());
    assert!(sample_rate_margin(&DMatrix::from_element(1, 1, f64::NAN), 1e-3, &g).is_err());
}
