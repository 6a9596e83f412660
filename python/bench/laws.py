"""The ILNN law of `ilnn.Ilnn` with its default structure, written twice in Python: with numpy arrays and with
plain floats. Both give the same `u` as `ilnn.Ilnn` (to 1e-12, `python/tests/test_bench_laws.py`), so
`bench_control.py` times the same computation three ways.

The structure is the defaults' (docs/config.md): the composite formulation, the constant basis (`φ = 1`),
accumulation kernels, lead 1, `K2 = 0`, no learned `Ĝ`, and a diagonal-inertia nominal `Ĝ_0 = diag(1/Î)`, so
`Ĝ⁺ = diag(Î)`. Per sample `k`, with `e_q = q_d(k) − q`, `e_v = q̇_d(k) − q̇`:

    ẽ = e_v + Λ e_q,   ẽ_Δ = ẽ − ε sat(ẽ / ε)
    (network k − 1 first adds ẽ_Δ to its sums: S_x[k−1] += ẽ_Δ, S_f[k−1] += ẽ_Δ)
    x̂̇_d = Γ (S_x[k] + ẽ_Δ),   f̂ = −Γ_f (S_f[k] + ẽ_Δ)
    u = Î ⊙ (x̂̇_d − f̂ + K_p e_q + K_d e_v)

and `end_trial` lets the last network learn from the error at the end.
"""

import numpy as np


def settings(inertia, lam, kp, kd, gamma, gamma_f, eps) -> dict:
    """The `ilnn.Ilnn` settings of this law (every value per joint)."""
    return {
        "formulation": {"kind": "composite", "lambda": list(lam), "kp": list(kp), "kd": list(kd)},
        "gamma": list(gamma), "gamma_f": list(gamma_f), "deadzone": list(eps),
        "nominal": {"kind": "diagonal_inertia", "inertia": list(inertia)},
    }


class NumpyIlnn:
    """The law with numpy arrays: one vector operation per step of the formula."""

    def __init__(self, q_des, qd_des, inertia, lam, kp, kd, gamma, gamma_f, eps):
        self.q_des, self.qd_des = np.asarray(q_des, float), np.asarray(qd_des, float)
        self.inertia, self.lam, self.kp, self.kd = (np.asarray(v, float) for v in (inertia, lam, kp, kd))
        self.gamma, self.gamma_f, self.eps = (np.asarray(v, float) for v in (gamma, gamma_f, eps))
        self.sx = np.zeros(self.q_des.shape)
        self.sf = np.zeros(self.q_des.shape)
        self.dof = self.q_des.shape[1]
        self.prev = None

    def begin_trial(self):
        self.prev = None

    def _errors(self, k, x):
        eq = self.q_des[k] - x[:self.dof]
        ev = self.qd_des[k] - x[self.dof:]
        et = ev + self.lam * eq
        etd = np.where(et > self.eps, et - self.eps, np.where(et < -self.eps, et + self.eps, 0.0))
        return eq, ev, etd

    def control(self, k, x):
        eq, ev, etd = self._errors(k, x)
        if self.prev is not None:
            self.sx[self.prev] += etd
            self.sf[self.prev] += etd
        xdot = self.gamma * (self.sx[k] + etd)
        fhat = -self.gamma_f * (self.sf[k] + etd)
        self.prev = k
        return self.inertia * (xdot - fhat + self.kp * eq + self.kd * ev)

    def end_trial(self, x_end):
        if self.prev is not None:
            _, _, etd = self._errors(self.prev + 1, x_end)
            self.sx[self.prev] += etd
            self.sf[self.prev] += etd
        self.prev = None


class FloatIlnn:
    """The law with plain Python floats and lists: one loop over the joints, no numpy."""

    def __init__(self, q_des, qd_des, inertia, lam, kp, kd, gamma, gamma_f, eps):
        self.q_des = [[float(v) for v in row] for row in q_des]
        self.qd_des = [[float(v) for v in row] for row in qd_des]
        self.params = list(zip(*(list(map(float, v)) for v in (inertia, lam, kp, kd, gamma, gamma_f, eps))))
        self.dof = len(self.params)
        self.sx = [[0.0] * self.dof for _ in self.q_des]
        self.sf = [[0.0] * self.dof for _ in self.q_des]
        self.prev = None

    def begin_trial(self):
        self.prev = None

    def control(self, k, x):
        dof, qd, qdd = self.dof, self.q_des[k], self.qd_des[k]
        sx, sf = self.sx[k], self.sf[k]
        sx_prev = self.sx[self.prev] if self.prev is not None else None
        sf_prev = self.sf[self.prev] if self.prev is not None else None
        u = [0.0] * dof
        for j, (inertia, lam, kp, kd, gamma, gamma_f, eps) in enumerate(self.params):
            eq = qd[j] - x[j]
            ev = qdd[j] - x[dof + j]
            et = ev + lam * eq
            etd = et - eps if et > eps else (et + eps if et < -eps else 0.0)
            if sx_prev is not None:
                sx_prev[j] += etd
                sf_prev[j] += etd
            xdot = gamma * (sx[j] + etd)
            fhat = -gamma_f * (sf[j] + etd)
            u[j] = inertia * (xdot - fhat + kp * eq + kd * ev)
        self.prev = k
        return u

    def end_trial(self, x_end):
        if self.prev is not None:
            k, dof = self.prev + 1, self.dof
            for j, (_, lam, _, _, _, _, eps) in enumerate(self.params):
                et = (self.qd_des[k][j] - x_end[dof + j]) + lam * (self.q_des[k][j] - x_end[j])
                etd = et - eps if et > eps else (et + eps if et < -eps else 0.0)
                self.sx[self.prev][j] += etd
                self.sf[self.prev][j] += etd
        self.prev = None


def reference(dof: int, samples: int, period: float):
    """A sine per joint (amplitudes 0.2 to 0.5 rad, 0.5 to 1 Hz) as `q_des`, `qd_des` of shape (samples + 1, dof)."""
    t = np.arange(samples + 1)[:, None] * period
    amp = np.linspace(0.2, 0.5, dof)[None, :]
    w = 2 * np.pi * np.linspace(0.5, 1.0, dof)[None, :]
    return amp * np.sin(w * t), amp * w * np.cos(w * t)


def problem(dof: int, samples: int = 1000, period: float = 0.001):
    """The reference and the law's parameters for `dof` joints (the gains of the automatic choice at 1 kHz)."""
    q_des, qd_des = reference(dof, samples, period)
    params = dict(
        inertia=np.linspace(0.5, 2.0, dof), lam=[20.0] * dof, kp=[400.0] * dof, kd=[40.0] * dof,
        gamma=[150.0] * dof, gamma_f=[150.0] * dof, eps=[5e-5] * dof,
    )
    return q_des, qd_des, params


def measured_states(q_des, qd_des, trial: int) -> np.ndarray:
    """States near the reference (`[q, qd]` plus 1e-3 Gaussian noise, seeded by the trial), shape (N + 1, 2 dof)."""
    rng = np.random.default_rng(trial)
    return np.ascontiguousarray(np.hstack([q_des, qd_des]) + 1e-3 * rng.standard_normal((len(q_des), 2 * q_des.shape[1])))
