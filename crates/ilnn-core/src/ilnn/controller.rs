//! The ILNN controller: construction, the nominal `Ĝ_0`, and the per-sample law (5) as a [`Controller`].

use crate::error::{ConfigError, CoreError};
use crate::ilnn::basis::Basis;
use crate::ilnn::deadzone::deadzone;
use crate::ilnn::law::DampedSolver;
use crate::problem::reference::Reference;
use crate::trial::controller::{Controller, Learner};
use crate::trial::log::TrialNotes;
use crate::trial::schedule::Extension;

use super::config::NominalModel;
use super::settings::IlnnSettings;
use super::state::{IlnnState, check_shape, g_direction};

/// Per-sample pseudo-inverse cache for state-independent bases (`m × n` per sample, row-major).
#[derive(Debug, Clone)]
pub(super) struct PinvCache {
    pub(super) pinv: Vec<f64>,
    pub(super) valid: Vec<bool>,
}

/// The inputs' limits `u_lo ≤ u ≤ u_hi` (N·m for an arm's torques), one pair per input.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct InputLimits {
    pub(super) lo: Vec<f64>,
    pub(super) hi: Vec<f64>,
}

/// The ILNN controller.
///
/// ```
/// use ilnn_core::{Controller, Ilnn, IlnnConfig, Learner, Reference};
/// // One joint, three samples; the default settings checked for one joint and one input.
/// let r = Reference::from_positions(1e-3, 1, vec![0.0, 1e-3, 2e-3]).unwrap();
/// let mut ilnn = Ilnn::new(IlnnConfig::default().validate(1, 1).unwrap(), &r).unwrap();
/// let mut u = [0.0];
/// ilnn.begin_trial(0).unwrap();
/// ilnn.control(0, &[0.0, 0.0], &mut u).unwrap();
/// ilnn.control(1, &[0.0, 0.0], &mut u).unwrap(); // behind the reference: a positive torque
/// assert!(u[0] > 0.0);
/// let notes = ilnn.end_trial(2, &[0.0, 0.0]).unwrap();
/// assert!(notes.learned_samples > 0); // errors outside the deadzone changed the local networks
/// assert_eq!(ilnn.learned_state().unwrap().samples, 2); // one network per sample
/// ```
pub struct Ilnn {
    pub(super) s: IlnnSettings,
    pub(super) basis: Box<dyn Basis>,
    pub(super) reference: Reference,
    pub(super) state: IlnnState,
    pub(super) cache: Option<PinvCache>,
    pub(super) damped: DampedSolver,
    pub(super) eps_min: f64,
    pub(super) eps_max: f64,
    // Scratch (preallocated; the per-sample path allocates nothing).
    pub(super) xr: Vec<f64>,
    pub(super) e: Vec<f64>,
    pub(super) et: Vec<f64>,
    pub(super) etd: Vec<f64>,
    pub(super) phi: Vec<f64>,
    pub(super) acc: Vec<f64>,
    pub(super) v: Vec<f64>,
    pub(super) wpast: Vec<f64>,
    pub(super) gmat: Vec<f64>,
    pub(super) prev_phi: Vec<f64>,
    pub(super) prev_u: Vec<f64>,
    pub(super) prev_k: Option<usize>,
    pub(super) notes: TrialNotes,
    pub(super) u0: Vec<f64>,
    pub(super) w: Vec<f64>,
    pub(super) du: Vec<f64>,
    pub(super) nominal_model: Option<(Box<dyn NominalModel>, f64)>,
    /// The model behind `nominal.f = "model"`.
    pub(super) drift_model: Option<Box<dyn NominalModel>>,
    pub(super) g_scratch: Vec<f64>,
    /// The plant's input limits the learning does not wind up past (`anti_windup`).
    pub(super) limits: Option<InputLimits>,
    /// The anti-windup's scratch: the learned error with the winding part projected out (n), orthonormal
    /// rows of the input map (m × n), a unit vector (n) and its image (m).
    pub(super) etd_held: Vec<f64>,
    pub(super) windup_rows: Vec<f64>,
    pub(super) w_unit: Vec<f64>,
    pub(super) du_unit: Vec<f64>,
    /// The inputs whose rows are projected out already.
    pub(super) windup_taken: Vec<bool>,
}

impl Ilnn {
    /// A fresh controller with `Ĝ` at its nominal value and every other weight zero.
    pub fn new(settings: IlnnSettings, reference: &Reference) -> Result<Self, CoreError> {
        let basis = settings.config.basis.build(2 * settings.tracked)?;
        Self::with_basis(settings, reference, basis)
    }

    /// A fresh controller whose local networks use your own `basis` instead of `controller.basis` (which
    /// is then ignored): any [`Basis`] of `2·tracked` state inputs.
    ///
    /// ```
    /// use ilnn_core::{Basis, Ilnn, IlnnConfig, ReferenceSpec};
    /// // φ = [1, (q₀ − q_d,₀)/0.1]: a bias and one feature of the first joint's position error.
    /// struct BiasAndFirstJoint;
    /// impl Basis for BiasAndFirstJoint {
    ///     fn len(&self) -> usize { 2 }
    ///     fn eval(&self, x: &[f64], x_ref: &[f64], out: &mut [f64]) {
    ///         out[0] = 1.0;
    ///         out[1] = (x[0] - x_ref[0]) / 0.1;
    ///     }
    ///     fn constant_index(&self) -> Option<usize> { Some(0) }
    /// }
    /// let reference = ReferenceSpec::RestToRest { duration: 0.1, start: vec![0.0, 0.0], goal: vec![0.1, 0.0] }
    ///     .build(1e-3, std::path::Path::new(".")).unwrap();
    /// let settings = IlnnConfig::default().validate(2, 2).unwrap();
    /// let ilnn = Ilnn::with_basis(settings, &reference, Box::new(BiasAndFirstJoint)).unwrap();
    /// assert_eq!(ilnn.state().basis_len, 2);
    /// ```
    pub fn with_basis(settings: IlnnSettings, reference: &Reference, basis: Box<dyn Basis>) -> Result<Self, CoreError> {
        let (n, m, l) = (settings.n, settings.m, basis.len());
        let samples = reference.intervals();
        let modes = [settings.kernel.modes(), settings.kernel_f.modes(), settings.kernel_g.modes()];
        let mut state = IlnnState {
            n,
            m,
            basis_len: l,
            samples,
            modes,
            xdot: vec![0.0; samples * modes[0] * n],
            wf: vec![0.0; samples * modes[1] * n * l],
            wg: vec![0.0; samples * modes[2] * n * l * m],
            g_offset: vec![0.0; samples * n * l * m],
            updates: vec![0; samples],
            nominal_set: vec![false; samples],
            f_offset: Vec::new(),
            f_set: Vec::new(),
            learn_step: Vec::new(),
            windup_error: Vec::new(),
        };
        // Ŵ_l(init): weights with φ_k(x_d)ᵀ Ŵ_l = row l of Ĝ_0, along g_direction.
        let mut xr = vec![0.0; 2 * settings.tracked];
        let mut phi = vec![0.0; l];
        let mut dir = vec![0.0; l];
        for k in 0..samples {
            reference.state_at(k, &mut xr);
            if !g_direction(basis.as_ref(), &xr, &mut phi, &mut dir) {
                return Err(
                    ConfigError::new("controller.basis", "φ_k(x_d) is zero: the basis cannot represent Ĝ_0").into()
                );
            }
            let off = &mut state.g_offset[k * n * l * m..(k + 1) * n * l * m];
            for r in 0..n {
                for a in 0..l {
                    for b in 0..m {
                        off[(r * l + a) * m + b] = settings.g0[r * m + b] * dir[a];
                    }
                }
            }
        }
        let mut c = Self::from_parts(settings, reference, state, basis)?;
        // The projection applies to Ĝ_0 too: clamp its singular values into the band.
        for k in 0..samples {
            c.project_g(k);
        }
        c.notes = TrialNotes::default();
        Ok(c)
    }

    /// A controller that continues from saved learned state.
    pub fn with_state(settings: IlnnSettings, reference: &Reference, state: IlnnState) -> Result<Self, CoreError> {
        let basis = settings.config.basis.build(2 * settings.tracked)?;
        Self::from_parts(settings, reference, state, basis)
    }

    /// The controller from settings, reference, learned state and basis, after checking the state's shape.
    fn from_parts(
        settings: IlnnSettings,
        reference: &Reference,
        state: IlnnState,
        basis: Box<dyn Basis>,
    ) -> Result<Self, CoreError> {
        check_shape(&settings, reference, basis.len(), &state)?;
        let (n, m, l, samples) = (settings.n, settings.m, basis.len(), reference.intervals());
        let cache = basis
            .is_state_independent()
            .then(|| PinvCache { pinv: vec![0.0; samples * m * n], valid: vec![false; samples] });
        let eps_min = settings.eps.iter().copied().fold(f64::INFINITY, f64::min);
        let eps_max = settings.eps.iter().copied().fold(0.0, f64::max);
        let damped = DampedSolver::new(n, m, settings.config.damping);
        Ok(Self {
            basis,
            reference: reference.clone(),
            state,
            cache,
            damped,
            eps_min,
            eps_max,
            xr: vec![0.0; 2 * settings.tracked],
            e: vec![0.0; 2 * settings.tracked],
            et: vec![0.0; n],
            etd: vec![0.0; n],
            phi: vec![0.0; l],
            acc: vec![0.0; n],
            v: vec![0.0; n],
            wpast: vec![0.0; n * l * m.max(1)],
            gmat: vec![0.0; n * m],
            prev_phi: vec![0.0; l],
            prev_u: vec![0.0; m],
            prev_k: None,
            notes: TrialNotes::default(),
            u0: vec![0.0; m],
            w: vec![0.0; n],
            du: vec![0.0; m],
            nominal_model: None,
            drift_model: None,
            g_scratch: vec![0.0; n * m],
            limits: None,
            etd_held: vec![0.0; n],
            windup_rows: vec![0.0; m * n],
            w_unit: vec![0.0; n],
            du_unit: vec![0.0; m],
            windup_taken: vec![false; m],
            s: settings,
        })
    }

    /// Set each network's `Ĝ_0` from `model` at the state measured when it first acts (`nominal.along_path`),
    /// times `scale`.
    pub fn set_nominal_model(&mut self, model: Box<dyn NominalModel>, scale: f64) {
        if self.state.nominal_set.len() != self.state.samples {
            self.state.nominal_set = vec![false; self.state.samples];
        }
        self.nominal_model = Some((model, scale));
    }

    /// Start each network's `f̂` from `model`'s drift at the state measured when it first acts
    /// (`nominal.f = "model"`): `f̂_k(x) = f̂_0[k] + (the learned part)`, so that the networks learn only the
    /// model's error. A departure from the paper, whose `f̂` starts at zero.
    ///
    /// ```
    /// use ilnn_core::{Controller, CoreError, Ilnn, IlnnConfig, NominalModel, Reference};
    /// struct Gravity; // ÿ = −9.81 + u
    /// impl NominalModel for Gravity {
    ///     fn input_matrix(&mut self, _: &[f64], out: &mut [f64]) -> Result<(), CoreError> { out[0] = 1.0; Ok(()) }
    ///     fn drift(&mut self, _: &[f64], out: &mut [f64]) -> Result<(), CoreError> { out[0] = -9.81; Ok(()) }
    /// }
    /// let r = Reference::from_positions(0.01, 1, vec![0.0; 3]).unwrap();
    /// let settings = IlnnConfig::default().validate(1, 1).unwrap();
    /// let (mut plain, mut seeded) = (Ilnn::new(settings.clone(), &r).unwrap(), Ilnn::new(settings, &r).unwrap());
    /// seeded.set_drift_model(Box::new(Gravity));
    /// let (mut a, mut b) = ([0.0], [0.0]);
    /// plain.control(0, &[0.0, 0.0], &mut a).unwrap();
    /// seeded.control(0, &[0.0, 0.0], &mut b).unwrap();
    /// assert!((b[0] - a[0] - 9.81).abs() < 1e-12); // Ĝ_0 = 1: the torque that holds the drift
    /// ```
    pub fn set_drift_model(&mut self, model: Box<dyn NominalModel>) {
        let (samples, n) = (self.state.samples, self.s.n);
        if self.state.f_offset.len() != samples * n {
            self.state.f_offset = vec![0.0; samples * n];
            self.state.f_set = vec![false; samples];
        }
        self.drift_model = Some(model);
    }

    /// `f̂_0[k]` from the drift model at `x` (first visit of network `k`).
    fn drift_from_model(&mut self, k: usize, x: &[f64]) -> Result<(), CoreError> {
        let Some(model) = self.drift_model.as_mut() else { return Ok(()) };
        if self.state.f_set[k] {
            return Ok(());
        }
        let n = self.s.n;
        model.drift(x, &mut self.state.f_offset[k * n..(k + 1) * n])?;
        self.state.f_set[k] = true;
        Ok(())
    }

    /// `Ĝ_0[k]` from the plant model at `x`, along the weight direction (first visit of network `k`).
    fn nominal_from_model(&mut self, k: usize, x: &[f64]) -> Result<(), CoreError> {
        let Some((model, scale)) = self.nominal_model.as_mut() else { return Ok(()) };
        if self.state.nominal_set[k] {
            return Ok(());
        }
        model.input_matrix(x, &mut self.g_scratch)?;
        let scale = *scale;
        self.g_scratch.iter_mut().for_each(|g| *g *= scale);
        self.write_nominal(k);
        Ok(())
    }

    /// Give network `k` its own nominal `Ĝ_0[k]` (row-major `n × m`, as it will act: no further scale),
    /// projected into `sv_band` like the common one; for a nominal along the reference, set before the first
    /// trial. Rows that are structural zeros stay zero.
    ///
    /// # Panics
    /// If `k` is not a sample of the reference or `g` does not have `n · m` values.
    pub fn set_nominal_at(&mut self, k: usize, g: &[f64]) {
        assert_eq!(g.len(), self.s.n * self.s.m, "Ĝ_0[k] needs n · m values");
        if self.state.nominal_set.len() != self.state.samples {
            self.state.nominal_set = vec![false; self.state.samples];
        }
        self.reference.state_at(k, &mut self.xr);
        self.g_scratch.copy_from_slice(g);
        self.write_nominal(k);
        let notes = std::mem::take(&mut self.notes);
        self.project_g(k);
        self.notes = notes;
    }

    /// Write `g_scratch` as `Ĝ_0[k]` along the weight direction at `x_d(t_k)` (in `xr`).
    fn write_nominal(&mut self, k: usize) {
        let (n, m, l) = (self.s.n, self.s.m, self.state.basis_len);
        let dir = &mut self.wpast[..l];
        g_direction(self.basis.as_ref(), &self.xr, &mut self.phi, dir);
        let off = &mut self.state.g_offset[k * n * l * m..(k + 1) * n * l * m];
        for r in 0..n {
            for a in 0..l {
                for b in 0..m {
                    let g = if self.s.zero_rows[r] { 0.0 } else { self.g_scratch[r * m + b] };
                    off[(r * l + a) * m + b] = g * dir[a];
                }
            }
        }
        self.state.nominal_set[k] = true;
        if let Some(c) = &mut self.cache {
            c.valid[k] = false;
        }
    }

    /// `u = S (Ĝ_k S)⁺ v` of eq. (5) (`S` of `input_weight`, the identity by default): the cached
    /// pseudo-inverse for a state-independent basis, the damped solve otherwise.
    fn solve_law(&mut self, k: usize, u: &mut [f64]) {
        let (n, m) = (self.s.n, self.s.m);
        if self.cache.is_some() {
            if !self.cache.as_ref().is_some_and(|c| c.valid[k]) {
                self.refresh_pinv(k);
            }
            let c = self.cache.as_ref().expect("cache present");
            let p = &c.pinv[k * m * n..(k + 1) * m * n];
            for (b, ub) in u.iter_mut().enumerate() {
                *ub = (0..n).map(|r| p[b * n + r] * self.v[r]).sum();
            }
        } else {
            self.eval_g(k);
            let scale = &self.s.input_scale;
            crate::ilnn::law::damped_weighted(&mut self.damped, &self.gmat, scale, &mut self.g_scratch, &self.v, u);
        }
    }

    /// The learned state (plain data).
    pub fn state(&self) -> &IlnnState {
        &self.state
    }

    /// The validated settings.
    pub fn settings(&self) -> &IlnnSettings {
        &self.s
    }

    /// Start every never-trained network in `range` from network `src`'s weights (segmental option).
    pub fn init_untrained_from(&mut self, src: usize, range: std::ops::Range<usize>) {
        for k in range {
            if self.state.updates[k] == 0 {
                self.state.copy_network(src, k);
                if let Some(c) = &mut self.cache {
                    c.valid[k] = false;
                }
            }
        }
    }
}

impl Controller for Ilnn {
    fn name(&self) -> &str {
        "ilnn"
    }

    fn begin_trial(&mut self, _trial: usize) -> Result<(), CoreError> {
        self.prev_k = None;
        self.notes = TrialNotes::default();
        Ok(())
    }

    fn control(&mut self, k: usize, x: &[f64], u: &mut [f64]) -> Result<(), CoreError> {
        let (n, l) = (self.s.n, self.state.basis_len);
        let modes = self.state.modes;
        // Error at k.
        self.reference.state_at(k, &mut self.xr);
        for s in 0..self.e.len() {
            self.e[s] = self.xr[s] - x[s];
        }
        self.tracked_error();
        deadzone(&self.et, &self.s.eps, &mut self.etd);
        // Lead 1: network k−1 learns from the error at k with the φ, u it applied.
        if self.s.config.lead == 1
            && let Some(k_prev) = self.prev_k.take()
        {
            self.learn(k_prev, true);
            self.reference.state_at(k, &mut self.xr);
        }
        if self.nominal_model.is_some() {
            self.nominal_from_model(k, x)?;
        }
        if self.drift_model.is_some() {
            self.drift_from_model(k, x)?;
        }
        self.basis.eval(x, &self.xr, &mut self.phi);
        // x̂̇_d (eq. 7), with the current trial's term.
        let gamma = &self.s.gamma;
        self.s.kernel.output(
            &self.state.xdot[k * modes[0] * n..(k + 1) * modes[0] * n],
            Some(&self.etd),
            |r| gamma[r],
            &mut self.acc,
        );
        // − f̂ (eq. 9): f̂_r = −Γ_f,r (W_past,r · φ + F_f(0) ẽ_Δ,r ‖φ‖²).
        let w = &mut self.wpast[..n * l];
        self.s.kernel_f.output(&self.state.wf[k * modes[1] * n * l..(k + 1) * modes[1] * n * l], None, |_| 1.0, w);
        let p2: f64 = self.phi.iter().map(|p| p * p).sum();
        let f0 = self.s.kernel_f.f(0);
        for r in 0..n {
            let dot: f64 = (0..l).map(|a| w[r * l + a] * self.phi[a]).sum();
            let fhat = -self.s.gamma_f[r] * (dot + f0 * self.etd[r] * p2);
            self.acc[r] -= fhat + self.state.f_offset.get(k * n + r).copied().unwrap_or(0.0);
        }
        // + K_fb e: u' = x̂̇_d − f̂ + K_fb e.
        let dof = self.s.tracked;
        if self.s.composite {
            for j in 0..dof {
                self.acc[j] += self.s.fb[j] * self.e[j] + self.s.fb[dof + j] * self.e[dof + j];
            }
        } else {
            for r in 0..n {
                self.acc[r] += self.s.fb[r] * self.e[r];
            }
        }
        // + K2 ẽ.
        let unorm = self.acc.iter().map(|a| a * a).sum::<f64>().sqrt();
        let (k2, premise) = self.s.config.k2.gain(unorm, self.eps_min, self.eps_max);
        if !premise {
            self.notes.k2_premise_failed = true;
        }
        self.notes.k2_max = Some(self.notes.k2_max.unwrap_or(0.0).max(k2));
        for r in 0..n {
            self.v[r] = self.acc[r] + k2 * self.et[r];
        }
        self.solve_law(k, u);
        if self.s.null_space.is_some() {
            self.null_space_term(k, x, u)?;
        }
        self.prev_u.copy_from_slice(u);
        if self.s.config.lead == 1 {
            self.prev_phi.copy_from_slice(&self.phi);
            self.prev_k = Some(k);
        } else {
            self.learn(k, false);
        }
        Ok(())
    }

    fn end_trial(&mut self, _k_end: usize, x_end: &[f64]) -> Result<TrialNotes, CoreError> {
        if let Some(k_prev) = self.prev_k.take() {
            let k = k_prev + 1;
            self.reference.state_at(k, &mut self.xr);
            for s in 0..self.e.len() {
                self.e[s] = self.xr[s] - x_end[s];
            }
            self.tracked_error();
            deadzone(&self.et, &self.s.eps, &mut self.etd);
            self.learn(k_prev, true);
        }
        Ok(std::mem::take(&mut self.notes))
    }

    fn parameter_count(&self) -> usize {
        let (n, l, m) = (self.s.n, self.state.basis_len, self.s.m);
        let g = if self.s.gamma_g.iter().any(|g| *g > 0.0) { n * l * m } else { 0 };
        self.state.samples * (n + n * l + g)
    }
}

impl Learner for Ilnn {
    type State = IlnnState;

    fn learned_state(&self) -> Option<IlnnState> {
        Some(self.state.clone())
    }

    fn restore_state(&mut self, st: IlnnState) -> Result<(), CoreError> {
        // The same basis (a user's own included) and the model behind `nominal.along_path`, which still serves
        // the networks not visited before the checkpoint.
        check_shape(&self.s, &self.reference, self.basis.len(), &st)?;
        // The shape matches, so `from_parts` cannot fail and the basis is moved, not lost.
        let basis = std::mem::replace(&mut self.basis, Box::new(crate::ilnn::basis::ConstantBasis));
        let (nominal_model, drift_model) = (self.nominal_model.take(), self.drift_model.take());
        let mut restored = Ilnn::from_parts(self.s.clone(), &self.reference, st, basis)?;
        restored.nominal_model = nominal_model;
        restored.drift_model = drift_model;
        restored.limits = self.limits.take();
        restored.keep_windup_evidence();
        *self = restored;
        Ok(())
    }

    fn horizon_extended(&mut self, ext: Extension, init_from_last: bool) {
        if init_from_last && ext.from > 0 {
            self.init_untrained_from(ext.from - 1, ext.from..ext.to);
        }
    }

    fn set_learning_steps(&mut self, steps: &[f64]) -> bool {
        if steps.len() != self.s.n {
            return false;
        }
        self.state.learn_step = if steps.iter().all(|s| *s == 1.0) { Vec::new() } else { steps.to_vec() };
        true
    }
}
