//! The iterative learning neural network controller: one independent local network per sample `k`,
//! trained across trials by the accumulation laws (7), (9), (10) and applied through the least-norm law (5).
//!
//! Three pieces, kept apart (settings → validated settings → learned state):
//! - [`IlnnConfig`] (`config`): plain serde data with documented units and defaults; [`IlnnConfig::validate`] checks it
//!   against the plant's dimensions and gives [`IlnnSettings`];
//! - [`IlnnState`] (`state`): the learned state (running kernel sums of every local network), plain serde data that
//!   can be saved, restored and replayed without this module's code;
//! - [`Ilnn`] (`controller`, with the laws in `learning`): the algorithm, a [`Controller`](crate::Controller) that owns settings, state and preallocated scratch space.
//!
//! Per sample `k` of trial `i` (all with preallocated buffers, no allocation):
//!
//! ```text
//! e      = x_d(t_k) − x                                  (full state error, n_x)
//! ẽ      = C e                                           (tracked error, n; literal: C = I;
//!                                                          composite: ẽ_j = e_v,j + Λ_j e_q,j)
//! ẽ_Δ    = ẽ − ε ⊙ sat(ẽ ⊘ ε)                            (eq. 3)
//! x̂̇_d    = Γ ⊙ Σ_{j≤i} F(i−j) ẽ_Δ(k,j)                   (eq. 7)
//! Ŵ_f[k] = −Γ_f ⊙ Σ_{j≤i} F_f(i−j) ẽ_Δ(k,j) φ_k(x(k,j))ᵀ  (eq. 9)
//! Ŵ_l[k] = Ŵ_l(init) − Γ_g,l Σ_{j<i} F_g(i−j) ẽ_Δ,l(k,j) φ_k(x(k,j)) u(k,j)ᵀ   (eq. 10)
//! u      = Ĝ_k(x)⁺ (x̂̇_d − f̂_k(x) + K_fb e + K2 ẽ)          (eq. 5)
//! ```
//!
//! The `j = i` terms of (7) and (9) use the error measured now, before `u` is computed; the terms of past
//! trials pair the control at `k` with the error at `k + lead` (default lead 1: a torque applied at `k`
//! first shows in `x(k+1)`). The `Ĝ` law's own `j = i` term needs `u(k,i)` and takes effect from the next
//! trial. `K_fb e` is `K1 ⊙ e` (literal) or `Kp ⊙ e_q + Kd ⊙ e_v` (composite).
//!
//! `settings` turns the config into checked [`IlnnSettings`]; `plant_checks` holds what those settings imply
//! for a plant and a reference before anything runs (error floor, projection band, the basis' reach); their
//! sample-rate margin is analysis ([`crate::analysis::ilnn_margin`]).
//!
//! The method's building blocks, one file each: the positive-real [`kernel`]s, the [`basis`] functions of the
//! local networks, the [`deadzone`] of (3), the least-norm [`law`] of (5) and the five [`gains`]; the learning
//! does not wind up against the plant's input limits (`anti_windup`, not in the paper, [`Ilnn::set_input_limits`]).

mod anti_windup;
pub mod basis;
mod config;
mod controller;
pub mod deadzone;
pub mod gains;
pub mod kernel;
pub mod law;
mod learning;
mod plant_checks;
mod settings;
mod state;

pub use config::{
    Formulation, IlnnConfig, NominalF, NominalFrom, NominalG, NominalModel, NullSpaceConfig, PERIOD_INERTIA_AUTO,
    PERIOD_INERTIA_AUTO_TASK,
};
pub use controller::Ilnn;
pub use plant_checks::SV_BAND_FACTOR;
pub use settings::IlnnSettings;
pub use state::IlnnState;
pub(crate) use state::g_direction;
