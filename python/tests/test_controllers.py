import pickle

import numpy as np
import pytest

import ilnn


def reference(n=3, dof=1):
    q = np.linspace(0.0, 0.002, n).reshape(n, 1).repeat(dof, axis=1)
    return np.ascontiguousarray(q), np.ones((n, dof))


def test_pd_by_hand():
    q, qd = reference(3, 1)
    pd = ilnn.Pd({"kp": [100.0], "kd": [2.0]}, q, qd, 0.001)
    u = pd.control(1, np.array([0.0, 0.5]))
    # τ = 100 (0.001 − 0) + 2 (1 − 0.5)
    assert u.shape == (1,) and abs(u[0] - 1.1) < 1e-12
    out = np.zeros(1)
    assert pd.control(1, np.array([0.0, 0.5]), out=out) is not None and abs(out[0] - 1.1) < 1e-12
    assert pd.state() is None and pd.parameter_count == 0


def test_shapes_dtypes_and_settings_are_checked():
    q, qd = reference(3, 1)
    pd = ilnn.Pd(None, q, qd, 0.001)
    with pytest.raises(TypeError, match="float64"):
        pd.control(0, np.array([0.0, 0.0], dtype=np.float32))
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        pd.control(0, np.zeros(3))
    with pytest.raises(ValueError, match="past the reference"):
        pd.control(5, np.zeros(2))
    # Bad settings are `ilnn.ConfigError` (a ValueError) with the key at fault.
    for make, key in [(lambda: ilnn.Pd({"kp": [-1.0]}, q, qd, 0.001), "baselines.pd.kp"),
                      (lambda: ilnn.Ilnn({"gamma": [-1.0]}, q, qd, 0.001), "controller.gamma"),
                      (lambda: ilnn.Ilnn({"nope": 1}, q, qd, 0.001), "controller.nope"),
                      (lambda: ilnn.Controller("pd", {"kd": "x"}, q, qd, 0.001), "baselines.pd.kd")]:
        with pytest.raises(ilnn.ConfigError, match=key.replace(".", r"\.")) as e:
            make()
        assert e.value.key == key and isinstance(e.value, ValueError), (e.value.key, key)
    with pytest.raises(ValueError, match="must match"):
        ilnn.Pd(None, q, np.ones((2, 1)), 0.001)
    # NaN in a setting: named by its key and index (JSON, which carries settings, has no NaN).
    for bad in ([float("nan")], np.array([np.inf])):
        with pytest.raises(ilnn.ConfigError, match=r"invalid `controller\.gamma`: the value at index 0 is not finite") as e:
            ilnn.Ilnn({"gamma": bad}, q, qd, 0.001)
        assert e.value.key == "controller.gamma"
    # A bad period: said once, in the reference's words.
    with pytest.raises(ValueError, match=r"^invalid reference: the sample period must be positive") as e:
        ilnn.Pd(None, q, qd, -1.0)
    assert "reference: reference" not in str(e.value)
    # A negative setting names the value and its index, not the index alone.
    with pytest.raises(ilnn.ConfigError, match=r"-1 \(at index 0\) must not be negative"):
        ilnn.Ilnn({"gamma": [-1.0]}, q, qd, 0.001)


def test_the_ilnn_learns_and_its_state_round_trips():
    q, qd = reference(4, 2)
    settings = {"nominal": {"kind": "diagonal_inertia", "inertia": [1.0]}}
    a = ilnn.Ilnn(settings, q, qd, 0.001)
    x = np.zeros(4)
    a.begin_trial(0)
    for k in range(3):
        a.control(k, x)
    notes = a.end_trial(3, x)
    assert notes["learned_samples"] > 0
    state = a.state()
    b = ilnn.Ilnn.from_state(settings, q, qd, 0.001, state)
    a.begin_trial(1)
    b.begin_trial(1)
    assert np.array_equal(a.control(0, x), b.control(0, x)), "the restored ILNN acts as the original"
    with pytest.raises(ValueError):
        a.restore_state({"n": 1})


def test_learning_baselines_and_computed_torque():
    q, qd = reference(3, 2)
    for cls in (ilnn.AdaptiveRbf, ilnn.PdIlc):
        c = cls(None, q, qd, 0.001)
        c.begin_trial(0)
        c.control(0, np.zeros(4))
        c.control(1, np.zeros(4))
        c.end_trial(2, np.zeros(4))
        s = c.state()
        assert s is not None
        c.restore_state(s)
        d = cls.from_state(None, q, qd, 0.001, s)
        assert d.state() == s
    ct = ilnn.ComputedTorque(None, q, qd, 0.001, "models/two_link_arm.xml")
    u = ct.control(0, np.concatenate([q[0], qd[0]]))
    assert u.shape == (2,) and np.all(np.isfinite(u))
    with pytest.raises(ValueError, match="not_a_joint"):
        ilnn.ComputedTorque(None, q, qd, 0.001, "models/two_link_arm.xml", joints=["not_a_joint", "elbow"])


def test_every_registered_controller_is_built_by_name_as_its_typed_class_acts():
    q, qd = reference(4, 2)
    names = [c["name"] for c in ilnn.controllers()]
    assert names == ["ilnn", "rbf", "pd", "pd-ilc", "ct", "osc", "task-pd", "noilc", "gradient-ilc", "inversion-ilc",
                     "model-free-ilc"]
    assert {c["section"] for c in ilnn.controllers()} == {
        "controller", "baselines.rbf", "baselines.pd", "baselines.pd_ilc", "baselines.ct", "baselines.osc",
        "baselines.task_pd", "baselines.noilc", "baselines.gradient_ilc", "baselines.inversion_ilc",
        "baselines.model_free_ilc"}
    assert [c["name"] for c in ilnn.controllers() if c["task_space"]] == ["ilnn", "osc", "task-pd"]
    model = "models/two_link_arm.xml"
    settings = {"ilnn": {"nominal": {"kind": "diagonal_inertia", "inertia": [1.0]}}, "pd": {"kp": [50.0]}}
    typed = {
        "ilnn": lambda s: ilnn.Ilnn(s, q, qd, 0.001),
        "rbf": lambda s: ilnn.AdaptiveRbf(s, q, qd, 0.001),
        "pd": lambda s: ilnn.Pd(s, q, qd, 0.001),
        "pd-ilc": lambda s: ilnn.PdIlc(s, q, qd, 0.001),
        "ct": lambda s: ilnn.ComputedTorque(s, q, qd, 0.001, model),
    }
    # In joint space (J = I) operational-space control is computed torque and PD through Jᵀ is PD, with the
    # same default gains: the same torques up to rounding.
    twins = {"osc": "ct", "task-pd": "pd"}
    rng = np.random.default_rng(1)
    states = [rng.normal(0.0, 0.01, 4) for _ in range(3)]
    # The lifted ILC baselines have no typed class: two instances by name act alike.
    untyped = {"noilc", "gradient-ilc", "inversion-ilc", "model-free-ilc"}
    for name in names:
        s = settings.get(name)
        a = ilnn.Controller(name, s, q, qd, 0.001, model=model)
        b = ilnn.Controller(name, s, q, qd, 0.001, model=model) if name in untyped else typed[twins.get(name, name)](s)
        assert a.name == name and a.parameter_count == b.parameter_count
        for trial in range(2):
            a.begin_trial(trial)
            b.begin_trial(trial)
            for k, x in enumerate(states):
                ua, ub = a.control(k, x), b.control(k, x)
                if name in twins:
                    assert np.allclose(ua, ub, rtol=1e-9, atol=1e-9) and not np.array_equal(ua, 0 * ua), (name, k)
                else:
                    assert np.array_equal(ua, ub), (name, trial, k)
            assert a.end_trial(3, states[-1]) == b.end_trial(3, states[-1])
        assert a.state() == b.state(), name
        if a.state() is not None:
            c = ilnn.Controller(name, s, q, qd, 0.001, model=model)
            c.restore_state(a.state())
            assert c.state() == a.state()
    with pytest.raises(ValueError, match="choose from"):
        ilnn.Controller("pid", None, q, qd, 0.001)
    with pytest.raises(ValueError, match="baselines.pd.kp"):
        ilnn.Controller("pd", {"kp": [-1.0]}, q, qd, 0.001)
    with pytest.raises(ValueError, match="model="):
        ilnn.Controller("ct", None, q, qd, 0.001)


def test_out_must_be_writable_and_is_never_written_when_read_only():
    q, qd = reference(3, 1)
    pd = ilnn.Pd({"kp": [100.0], "kd": [2.0]}, q, qd, 0.001)
    frozen = np.zeros(1)
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match="out"):
        pd.control(1, np.array([0.0, 0.5]), out=frozen)
    assert frozen[0] == 0.0
    raw = bytes(8)
    over_bytes = np.frombuffer(raw, dtype=np.float64)
    with pytest.raises(ValueError, match="out"):
        pd.control(1, np.array([0.0, 0.5]), out=over_bytes)
    assert raw == bytes(8), "an immutable bytes object is never written"
    with pytest.raises(TypeError, match="`out` must be float64"):
        pd.control(1, np.array([0.0, 0.5]), out=np.zeros(1, dtype=np.float32))
    # A negative index is named as one, in Python's words.
    with pytest.raises(ValueError, match="`k` = -1 is negative"):
        pd.control(-1, np.array([0.0, 0.5]))
    with pytest.raises(ValueError, match="`i` = -2 is negative"):
        pd.begin_trial(-2)
    with pytest.raises(ValueError, match="shape"):
        pd.control(1, np.array([0.0, 0.5]), out=np.zeros(2))


def test_a_non_finite_state_raises_before_anything_learned_changes():
    q, qd = reference(4, 2)
    model = "models/two_link_arm.xml"
    x = np.zeros(4)
    for name in [c["name"] for c in ilnn.controllers()]:
        settings = {"nominal": {"kind": "diagonal_inertia", "inertia": [1.0]}} if name == "ilnn" else None
        c = ilnn.Controller(name, settings, q, qd, 0.001, model=model)
        c.begin_trial(0)
        c.control(0, x)
        before = c.state()
        for bad in (np.inf, np.nan):
            y = x.copy()
            y[1] = bad
            with pytest.raises(FloatingPointError, match=r"x\[1\]"):
                c.control(1, y)
            with pytest.raises(FloatingPointError, match=r"x_end\[1\]"):
                c.end_trial(3, y)
        assert c.state() == before, name
        c.control(1, x)
        c.end_trial(3, x)
        after = c.state()
        assert after is None or all(np.isfinite(v) for v in _numbers(after)), name
    assert repr(ilnn.Pd(None, q, qd, 0.001)) == "Pd('pd', inputs=2, states=4, samples=3, parameters=0)"


def _numbers(v):
    if isinstance(v, dict):
        for x in v.values():
            yield from _numbers(x)
    elif isinstance(v, list):
        for x in v:
            yield from _numbers(x)
    elif isinstance(v, (int, float)) and not isinstance(v, bool):
        yield float(v)


def test_controllers_work_from_any_thread():
    import threading

    q, qd = reference(4, 2)
    model = "models/two_link_arm.xml"
    x = np.full(4, 0.01)
    for name in [c["name"] for c in ilnn.controllers()]:
        settings = {"nominal": {"kind": "diagonal_inertia", "inertia": [1.0]}} if name == "ilnn" else None
        here = ilnn.Controller(name, settings, q, qd, 0.001, model=model)
        there = ilnn.Controller(name, settings, q, qd, 0.001, model=model)
        here.begin_trial(0)
        expected = [here.control(k, x).copy() for k in range(3)]
        got, failures = [], []

        def step():
            try:
                there.begin_trial(0)
                got.extend(there.control(k, x).copy() for k in range(3))
            except BaseException as e:  # a PanicException is not an Exception: catch everything
                failures.append(e)

        t = threading.Thread(target=step)
        t.start()
        t.join()
        assert not failures, (name, failures)
        assert all(np.array_equal(a, b) for a, b in zip(expected, got)), name
        assert there.state() == here.state() and repr(there).startswith("Controller(")


def test_settings_take_numbers_numpy_values_and_every_spelling_of_a_name():
    q, qd = reference(3, 2)
    lists = ilnn.Pd({"kp": [150.0], "kd": [2.0]}, q, qd, 0.001)
    scalars = ilnn.Pd({"kp": 150, "kd": 2.0}, q, qd, 0.001)
    arrays = ilnn.Pd({"kp": np.array([150.0, 150.0]), "kd": np.float64(2.0)}, q, qd, 0.001)
    x = np.array([0.0, 0.01, 0.5, 0.0])
    u = lists.control(1, x)
    assert np.array_equal(scalars.control(1, x), u) and np.array_equal(arrays.control(1, x), u)
    with pytest.raises(TypeError, match="plain data"):
        ilnn.Pd({"kp": object()}, q, qd, 0.001)
    a = ilnn.Controller("pd-ilc", None, q, qd, 0.001)
    b = ilnn.Controller("pd_ilc", None, q, qd, 0.001)
    assert a.name == b.name == "pd-ilc"
    exp = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 1, "controller.gamma": np.array([60.0])})
    assert set(exp.compare(["pd_ilc"])) == {"pd-ilc"}


def test_every_controller_pickles_and_copies_with_its_learned_state():
    import copy
    import pickle

    q, qd = reference(4, 2)
    model = "models/two_link_arm.xml"
    x = np.full(4, 0.01)
    settings = {"nominal": {"kind": "diagonal_inertia", "inertia": [1.0]}}
    made = [
        ilnn.Ilnn(settings, q, qd, 0.001),
        ilnn.Ilnn.from_experiment("examples/two_link.toml", {"trials": 2}),
        ilnn.AdaptiveRbf(None, q, qd, 0.001),
        ilnn.Pd({"kp": 50}, q, qd, 0.001),
        ilnn.PdIlc(None, q, qd, 0.001),
        ilnn.ComputedTorque(None, q, qd, 0.001, model),
    ] + [ilnn.Controller(c["name"], settings if c["name"] == "ilnn" else None, q, qd, 0.001, model=model)
         for c in ilnn.controllers()]
    for c in made:  # every one has 2 joints: x = [q, qd] of 4
        c.begin_trial(0)
        for k in range(3):
            c.control(k, x)
        c.end_trial(3, x)
        for make in (lambda: pickle.loads(pickle.dumps(c)), lambda: copy.copy(c), lambda: copy.deepcopy(c)):
            twin = make()  # of c as it is now (an adaptive controller's state moves with every sample)
            assert type(twin) is type(c) and twin.state() == c.state(), repr(c)
            c.begin_trial(1)
            twin.begin_trial(1)
            assert np.array_equal(twin.control(0, x), c.control(0, x)), repr(c)


def test_the_reference_is_one_read_only_array_not_a_copy_per_access():
    ctl = ilnn.Ilnn.from_experiment("examples/two_link.toml")
    assert ctl.q_des is ctl.q_des and ctl.qd_des is ctl.qd_des
    assert ctl.q_des.shape == (2001, 2) and not ctl.q_des.flags.writeable
    with pytest.raises(ValueError):
        ctl.q_des[0, 0] = 1.0


def test_settings_as_keyword_arguments_act_as_the_dict_and_every_controller_reports_its_dimensions():
    q, qd = reference(5, 2)
    x = np.full(4, 0.01)
    by_dict = ilnn.Pd({"kp": [150.0, 150.0], "kd": 20.0}, q, qd, 0.001)
    by_keywords = ilnn.Pd(None, q, qd, 0.001, kp=[150.0, 150.0], kd=20.0)
    mixed = ilnn.Controller("pd", {"kp": 150.0}, q, qd, 0.001, kd=20.0)
    assert by_dict.control(0, x).tolist() == by_keywords.control(0, x).tolist() == mixed.control(0, x).tolist()
    with pytest.raises(ilnn.ConfigError, match="given both") as both:
        ilnn.Pd({"kp": 1.0}, q, qd, 0.001, kp=2.0)
    assert both.value.key == "kp"
    with pytest.raises(ilnn.ConfigError) as bad:
        ilnn.Ilnn(None, q, qd, 0.001, gamma=[-1.0])
    assert bad.value.key == "controller.gamma"
    # A keyword-built controller pickles with its settings.
    assert pickle.loads(pickle.dumps(by_keywords)).control(0, x).tolist() == by_dict.control(0, x).tolist()
    model = "models/two_link_arm.xml"
    for c in [ilnn.Ilnn(None, q, qd, 0.001, inputs=2), by_dict, ilnn.AdaptiveRbf(None, q, qd, 0.001),
              ilnn.PdIlc(None, q, qd, 0.001), ilnn.ComputedTorque(None, q, qd, 0.001, model),
              ilnn.Controller("rbf", None, q, qd, 0.001)]:
        assert (c.joints, c.inputs, c.samples, c.period) == (2, 2, 4, 0.001), c


def test_isinstance_controller_is_the_protocol():
    q, qd = reference(5, 2)

    class Mine:
        """A controller of one's own, written to the protocol."""
        joints = inputs = 2
        samples, period, parameter_count = 4, 0.001, 0

        def begin_trial(self, i=0): ...
        def control(self, k, x, out=None): return np.zeros(2)
        def end_trial(self, k_end, x_end): return {}
        def state(self): return None
        def restore_state(self, state): ...

    for c in [ilnn.Ilnn(None, q, qd, 0.001), ilnn.Pd(None, q, qd, 0.001), ilnn.Controller("pd-ilc", None, q, qd, 0.001),
              Mine()]:
        assert isinstance(c, ilnn.Controller), c
    assert issubclass(ilnn.AdaptiveRbf, ilnn.Controller) and issubclass(Mine, ilnn.Controller)
    assert not isinstance(object(), ilnn.Controller) and not isinstance(np.zeros(2), ilnn.Controller)
    assert type(ilnn.Controller("pd", None, q, qd, 0.001)).__name__ == "Controller"


def test_messages_are_in_python_terms_and_paths_may_be_pathlib():
    from pathlib import Path

    q, qd = reference(5, 2)
    for settings in [{"lead": "a"}, {"lead": -1}, {"gamma": {"a": 1}}]:
        with pytest.raises(ilnn.ConfigError) as e:
            ilnn.Ilnn(settings, q, qd, 0.001)
        text = str(e.value)
        assert not any(w in text for w in ("usize", "u64", "f64", "Vec", "line 1", "column", "sequence")), text
    model = Path("models/two_link_arm.xml")
    a = ilnn.ComputedTorque(None, q, qd, 0.001, model)
    b = ilnn.Controller("ct", None, q, qd, 0.001, model=model)
    x = np.full(4, 0.01)
    assert a.control(0, x).tolist() == b.control(0, x).tolist()
    assert pickle.loads(pickle.dumps(b)).control(0, x).tolist() == a.control(0, x).tolist()


def _step_in_a_child(ctl, x):
    """Run in another process: the controller arrived by pickle; its torque at sample 1."""
    ctl.begin_trial(1)
    return ctl.control(1, x).tolist()


def test_a_learned_controller_crosses_to_another_process():
    import multiprocessing

    q, qd = reference(5, 2)
    ctl = ilnn.Ilnn({"nominal": {"kind": "diagonal_inertia", "inertia": [1.0, 1.0]}}, q, qd, 0.001)
    x = np.full(4, 0.01)
    ctl.begin_trial(0)
    for k in range(4):
        ctl.control(k, x)
    ctl.end_trial(4, x)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        there = pool.apply(_step_in_a_child, (ctl, x))
    assert there == _step_in_a_child(ctl, x)
    assert ctl.state()["xdot"] and any(v != 0.0 for v in np.ravel(ctl.state()["xdot"])), "it learned"


def test_a_trial_belongs_to_the_thread_that_began_it():
    import threading

    q, qd = reference(4, 2)
    x = np.full(4, 0.01)
    for c in (ilnn.Pd(None, q, qd, 0.001), ilnn.Controller("pd-ilc", None, q, qd, 0.001)):
        c.begin_trial(0)
        c.control(0, x)
        raised = []

        def step():
            for call in (lambda: c.control(1, x), lambda: c.end_trial(3, x)):
                try:
                    call()
                except RuntimeError as e:
                    raised.append(str(e))

        t = threading.Thread(target=step)
        t.start()
        t.join()
        assert len(raised) == 2 and all("begun on another thread" in m and "copy.deepcopy" in m for m in raised), raised
        # The thread that began it goes on; after the trial any thread may begin the next.
        c.control(1, x)
        c.end_trial(3, x)
        t = threading.Thread(target=lambda: (c.begin_trial(1), c.control(0, x), c.end_trial(3, x)))
        t.start()
        t.join()


def test_every_class_documents_its_settings_and_every_documented_key_is_one_it_takes():
    import re

    q, qd = reference(4, 2)
    model = "models/two_link_arm.xml"
    classes = [(ilnn.Ilnn, "controller", {}), (ilnn.Pd, "baselines.pd", {}), (ilnn.PdIlc, "baselines.pd_ilc", {}),
               (ilnn.AdaptiveRbf, "baselines.rbf", {}), (ilnn.ComputedTorque, "baselines.ct", {"model": model})]
    for cls, section, extra in classes:
        doc = cls.__doc__ or ""
        assert f"Settings: the keys of `[{section}]`" in doc, (cls, doc[:200])
        listed = [k for line in re.findall(r"^- ([^(]+) \(", doc, re.M) for k in line.split(", ")]
        assert len(listed) >= 2, (cls, listed)
        assert "default" in doc and ("N·m" in doc or "1/s" in doc), cls
        for key in (k for k in listed if "." not in k and " " not in k):
            # A value of the wrong type for the key: refused as that key (not as an unknown one).
            with pytest.raises(ilnn.ConfigError) as e:
                cls({key: "?"}, q, qd, 0.001, *extra.values())
            assert e.value.key == f"{section}.{key}" and "unknown field" not in str(e.value), (cls, key, str(e.value))
    assert "kp, kd (N·m/rad, N·m·s/rad per joint" in ilnn.Pd.__doc__
