"""The cost of `ctl.control` per call from a Python loop, against the same ILNN law written in numpy and in plain
Python floats (python/bench/laws.py), side by side on the same states, for 2 and 7 joints. Before timing, it
checks that all three give the same `u` (to 1e-12; `python/tests/test_bench_laws.py` holds the same). A
benchmark, not a test: it prints ratios; the figures depend on the machine.

    .deps/venv/bin/python python/bench/bench_control.py
"""

import time

import numpy as np

import ilnn
import laws

SAMPLES, PERIOD, REPEATS = 2000, 0.001, 5


def per_call(control, states, begin) -> float:
    """Seconds per call of `control(k, states[k])` over one trial (the best of REPEATS)."""
    best = np.inf
    for _ in range(REPEATS):
        begin()
        t = time.perf_counter()
        for k in range(SAMPLES):
            control(k, states[k])
        best = min(best, (time.perf_counter() - t) / SAMPLES)
    return best


def check_same_u(ctl, np_law, float_law, xs) -> float:
    """The largest |u − u_ilnn| of the two Python laws over one trial on `xs`, relative to the largest |u|."""
    ctl.begin_trial(0)
    np_law.begin_trial()
    float_law.begin_trial()
    worst = scale = 0.0
    for k in range(SAMPLES):
        u = ctl.control(k, xs[k])
        for got in (np_law.control(k, xs[k]), float_law.control(k, xs[k].tolist())):
            worst = max(worst, float(np.max(np.abs(np.asarray(got) - u))))
        scale = max(scale, float(np.max(np.abs(u))))
    return worst / scale


def bench(dof: int) -> dict[str, float]:
    q_des, qd_des, p = laws.problem(dof, SAMPLES, PERIOD)
    xs = laws.measured_states(q_des, qd_des, 0)
    xs_floats = xs.tolist()
    made = lambda: (ilnn.Ilnn(laws.settings(**p), q_des, qd_des, PERIOD), laws.NumpyIlnn(q_des, qd_des, **p),
                    laws.FloatIlnn(q_des, qd_des, **p))
    relative = check_same_u(*made(), xs)
    assert relative <= 1e-12, f"the laws differ from ilnn.Ilnn by {relative:.1e} (relative)"
    ctl, np_law, float_law = made()
    pd = ilnn.Pd(None, q_des, qd_des, PERIOD)
    out = np.empty(dof)
    times = {
        "ilnn.Ilnn.control": per_call(lambda k, x: ctl.control(k, x), xs, lambda: ctl.begin_trial(0)),
        "ilnn.Ilnn.control(out=)": per_call(lambda k, x: ctl.control(k, x, out), xs, lambda: ctl.begin_trial(0)),
        "numpy law": per_call(np_law.control, xs, np_law.begin_trial),
        "plain-float law": per_call(float_law.control, xs_floats, float_law.begin_trial),
        "ilnn.Pd.control(out=) (the call's overhead)": per_call(lambda k, x: pd.control(k, x, out), xs, lambda: None),
    }
    print(f"{dof} joints (same u to {relative:.0e} relative):")
    for name, s in times.items():
        print(f"  {name:<45} {s * 1e9:8.0f} ns per call")
    fastest = times["ilnn.Ilnn.control(out=)"]
    print(f"  numpy law / ilnn.Ilnn.control(out=)        {times['numpy law'] / fastest:6.1f}x")
    print(f"  plain-float law / ilnn.Ilnn.control(out=)  {times['plain-float law'] / fastest:6.1f}x")
    print(f"  plain-float law / ilnn.Ilnn.control        {times['plain-float law'] / times['ilnn.Ilnn.control']:6.1f}x")
    return times


def main():
    for dof in (2, 7):
        bench(dof)


if __name__ == "__main__":
    main()
