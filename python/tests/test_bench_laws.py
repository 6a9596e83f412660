"""The benchmark's two Python versions of the ILNN law (python/bench/laws.py, numpy and plain floats) give
`ilnn.Ilnn`'s `u` to 1e-12 on the same states, over three trials (so the learned sums agree too), for 2 and 7
joints: the benchmark times one computation three ways."""

import sys
from pathlib import Path

import numpy as np
import pytest

import ilnn

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
import laws  # noqa: E402


@pytest.mark.parametrize("dof", [2, 7])
def test_numpy_and_float_laws_give_ilnns_u(dof):
    samples, period = 300, 0.001
    q_des, qd_des, p = laws.problem(dof, samples, period)
    ctl = ilnn.Ilnn(laws.settings(**p), q_des, qd_des, period)
    mine = [laws.NumpyIlnn(q_des, qd_des, **p), laws.FloatIlnn(q_des, qd_des, **p)]
    worst, scale = 0.0, 0.0
    for trial in range(3):
        xs = laws.measured_states(q_des, qd_des, trial)
        ctl.begin_trial(trial)
        for law in mine:
            law.begin_trial()
        for k in range(samples):
            u = ctl.control(k, xs[k])
            for law in mine:
                worst = max(worst, float(np.max(np.abs(np.asarray(law.control(k, xs[k].tolist())) - u))))
            scale = max(scale, float(np.max(np.abs(u))))
        ctl.end_trial(samples, xs[samples])
        for law in mine:
            law.end_trial(xs[samples].tolist())
    assert scale > 1.0, scale  # the learned terms are in play, not a zero torque
    assert worst <= 1e-12 * scale, (worst, scale)
