"""Every controller of the registry built from an experiment in Python as `ilnn run` and `compare` build it:
torques bit for bit those of `compare`'s run, driven here through the run's own measured states."""

import pickle

import numpy as np
import pytest

import ilnn

#: The demo arm over 0.3 s (300 samples): short enough for the lifted ILCs' dense solves.
OVERRIDES = {"trials": 2, "reference.duration": 0.3, "reference.goal": [0.2, -0.15]}


@pytest.fixture(scope="module")
def experiment():
    return ilnn.Experiment.from_toml("examples/two_link.toml", overrides=OVERRIDES)


@pytest.fixture(scope="module")
def compared(experiment):
    return experiment.compare([c["name"] for c in ilnn.controllers()])


def replay(c, result) -> list[np.ndarray]:
    """`c` through both kept trials of `result`, fed the states that run measured; its torques per trial."""
    out = []
    for i in (0, 1):
        trace = result.traces[i]
        x = np.concatenate([trace["q"], trace["qd"]], axis=1)
        c.begin_trial(i)
        out.append(np.array([c.control(k, np.ascontiguousarray(x[k])) for k in range(len(trace["u"]))]))
        c.end_trial(len(trace["u"]), np.ascontiguousarray(x[-1]))
    return out


@pytest.mark.once
def test_every_controller_from_an_experiment_gives_compares_torques_bit_for_bit(experiment, compared):
    assert len(compared) == len(ilnn.controllers()) == 11, sorted(compared)
    for name, result in compared.items():
        c = ilnn.Controller.from_experiment(name, experiment)
        assert isinstance(c, ilnn.Controller) and c.name == name and c.samples == 300
        torques = replay(c, result)
        for i, u in enumerate(torques):
            assert np.array_equal(u, result.traces[i]["u"]), (name, i, np.max(np.abs(u - result.traces[i]["u"])))


def test_the_typed_classes_from_an_experiment_act_as_the_registrys(experiment, compared):
    for cls, name in [(ilnn.Ilnn, "ilnn"), (ilnn.Pd, "pd"), (ilnn.PdIlc, "pd-ilc"), (ilnn.AdaptiveRbf, "rbf"),
                      (ilnn.ComputedTorque, "ct")]:
        c = cls.from_experiment(experiment)
        assert type(c) is cls and c.name == name
        torques = replay(c, compared[name])
        for i, u in enumerate(torques):
            assert np.array_equal(u, compared[name].traces[i]["u"]), (name, i)
    # The derived feedback, not the defaults: a PD with every default tracks another torque.
    q = compared["pd"].traces[0]["q_des"]
    qd = compared["pd"].traces[0]["qd_des"]
    default = replay(ilnn.Pd(None, np.ascontiguousarray(q), np.ascontiguousarray(qd), 0.001), compared["pd"])
    assert not np.array_equal(default[0], compared["pd"].traces[0]["u"])


def test_a_controller_from_an_experiment_pickles_with_it(experiment, compared):
    c = ilnn.Controller.from_experiment("pd-ilc", experiment)
    replay(c, compared["pd-ilc"])
    twin = pickle.loads(pickle.dumps(c))
    assert twin.name == "pd-ilc" and twin.state() == c.state()
    with pytest.raises(ValueError, match="unknown controller|choose from"):
        ilnn.Controller.from_experiment("no-such", experiment)
    with pytest.raises(ValueError, match="overrides"):
        ilnn.Ilnn.from_experiment(experiment, {"trials": 3})
    with pytest.raises(TypeError, match="ilnn.Experiment"):
        ilnn.Ilnn.from_experiment(3)
