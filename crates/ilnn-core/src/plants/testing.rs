//! A conformance check every plant passes (in the spirit of Gymnasium's environment checker).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use crate::problem::plant::Plant;

thread_local! {
    static WATCH: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

/// A global allocator that counts the allocations of the current thread while [`count_allocations`] runs.
/// Declare it in a test binary: `#[global_allocator] static A: CountingAllocator = CountingAllocator;`.
pub struct CountingAllocator;

fn count() {
    // `try_with`: the thread-locals may be gone while a thread shuts down.
    if WATCH.try_with(|w| w.get()).unwrap_or(false) {
        let _ = ALLOCS.try_with(|a| a.set(a.get() + 1));
    }
}

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Run `f` and return its result with the number of heap allocations it made on this thread (only
/// meaningful where [`CountingAllocator`] is the global allocator).
pub fn count_allocations<T>(f: impl FnOnce() -> T) -> (T, usize) {
    ALLOCS.with(|a| a.set(0));
    WATCH.with(|w| w.set(true));
    let out = f();
    WATCH.with(|w| w.set(false));
    (out, ALLOCS.with(|a| a.get()))
}

/// Run `f` without counting its allocations (inside [`count_allocations`]): for what is not per sample, as
/// a model-based ILC's between-trial step.
pub fn uncounted<T>(f: impl FnOnce() -> T) -> T {
    let was = WATCH.with(|w| w.replace(false));
    let out = f();
    WATCH.with(|w| w.set(was));
    out
}

/// Check the [`Plant`] contract on `plant`, starting from `x0`, with a deterministic input sequence whose
/// amplitude is `amplitude` (per input):
/// - dimensions and sample period are positive;
/// - `reset(x0)` gives back exactly `x0`;
/// - two runs of the same inputs from the same reset are bit-identical, even after a different run in between;
/// - a non-finite input and an input of the wrong length are errors, not NaN states.
///
/// Returns a description of the first violation.
pub fn check_plant<P: Plant + ?Sized>(plant: &mut P, x0: &[f64], amplitude: f64, steps: usize) -> Result<(), String> {
    let (n, m) = (plant.state_dim(), plant.input_dim());
    if n == 0 || m == 0 {
        return Err(format!("dimensions must be positive, got n_x = {n}, m = {m}"));
    }
    let t = plant.sample_period();
    if !(t.is_finite() && t > 0.0) {
        return Err(format!("sample period must be positive, got {t}"));
    }
    if x0.len() != n {
        return Err(format!("x0 has {} values, the plant has {n} states", x0.len()));
    }
    let mut x = vec![0.0; n];
    let input = |k: usize, u: &mut [f64]| {
        for (j, v) in u.iter_mut().enumerate() {
            *v = amplitude * ((k as f64 * 0.01 + j as f64) * 3.7).sin();
        }
    };
    let mut run = |plant: &mut P, offset: usize| -> Result<Vec<f64>, String> {
        plant.reset(x0).map_err(|e| format!("reset failed: {e}"))?;
        plant.state(&mut x);
        if x.iter().zip(x0).any(|(a, b)| a.to_bits() != b.to_bits()) {
            return Err(format!("reset(x0) gave {x:?}, expected exactly {x0:?}"));
        }
        let mut u = vec![0.0; m];
        let mut out = Vec::with_capacity(steps * n);
        for k in 0..steps {
            input(k + offset, &mut u);
            plant.step(&u).map_err(|e| format!("step {k} failed: {e}"))?;
            plant.state(&mut x);
            out.extend_from_slice(&x);
        }
        Ok(out)
    };
    let a = run(plant, 0)?;
    let _different = run(plant, 1000)?;
    let b = run(plant, 0)?;
    if let Some(i) = a.iter().zip(&b).position(|(p, q)| p.to_bits() != q.to_bits()) {
        return Err(format!("repeat run differs at step {}, state {}: {} vs {}", i / n, i % n, a[i], b[i]));
    }
    plant.reset(x0).map_err(|e| format!("reset failed: {e}"))?;
    let mut bad = vec![0.0; m];
    bad[0] = f64::NAN;
    if plant.step(&bad).is_ok() {
        return Err("a NaN input was accepted".into());
    }
    plant.reset(x0).map_err(|e| format!("reset failed: {e}"))?;
    if plant.step(&vec![0.0; m + 1]).is_ok() {
        return Err("an input of the wrong length was accepted".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plants::analytic::{TwoLinkArm, TwoLinkParams};

    #[test]
    fn analytic_arm_conforms() {
        let mut arm = TwoLinkArm::new(TwoLinkParams::default()).unwrap();
        check_plant(&mut arm, &[0.1, -0.2, 0.0, 0.3], 5.0, 200).unwrap();
    }
}
