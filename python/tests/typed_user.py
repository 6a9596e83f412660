"""A user's script typed as the docs recommend: `mypy --strict` accepts it (test_typed.py), and it runs.

Every built-in controller, the registry's by name, one from an experiment, and a controller of the user's
own (a subclass of `ilnn.Controller`) are passed where an `ilnn.Controller` is expected."""

from typing import Any, Optional

import numpy as np

import ilnn


class Hold(ilnn.Controller):
    """A controller of the user's own: zero torque, nothing learned."""

    def __init__(self, joints: int, samples: int, period: float) -> None:
        self._joints, self._samples, self._period = joints, samples, period

    def begin_trial(self, i: int = 0) -> None:
        pass

    def control(self, k: int, x: ilnn.Array, out: Optional[ilnn.Array] = None) -> ilnn.Array:
        u = np.zeros(self._joints) if out is None else out
        u[:] = 0.0
        return u

    def end_trial(self, k_end: int, x_end: ilnn.Array) -> dict[str, Any]:
        return {}

    def state(self) -> Optional[dict[str, Any]]:
        return None

    def restore_state(self, state: dict[str, Any]) -> None:
        pass

    @property
    def parameter_count(self) -> int:
        return 0

    @property
    def joints(self) -> int:
        return self._joints

    @property
    def inputs(self) -> int:
        return self._joints

    @property
    def samples(self) -> int:
        return self._samples

    @property
    def period(self) -> float:
        return self._period


def first_torque(c: ilnn.Controller, x: ilnn.Array) -> float:
    """The largest torque of `c`'s first sample from state `x`."""
    c.begin_trial(0)
    u = c.control(0, x)
    c.end_trial(1, x)
    return float(np.max(np.abs(u)))


def main() -> list[str]:
    exp = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"reference.duration": 0.2})
    ilnn_ctl = ilnn.Ilnn.from_experiment(exp)
    q, qd, period = ilnn_ctl.q_des, ilnn_ctl.qd_des, ilnn_ctl.period
    controllers: list[ilnn.Controller] = [
        ilnn_ctl,
        ilnn.Ilnn(None, q, qd, period),
        ilnn.Pd.from_experiment(exp),
        ilnn.PdIlc(None, q, qd, period),
        ilnn.AdaptiveRbf.from_experiment(exp),
        ilnn.ComputedTorque(None, q, qd, period, exp.model),
        ilnn.Controller("pd", {"kp": 100.0}, q, qd, period),
        ilnn.Controller.from_experiment("noilc", exp),
        Hold(2, ilnn_ctl.samples, period),
    ]
    x = np.ascontiguousarray(ilnn_ctl.x0)
    names = []
    for c in controllers:
        assert isinstance(c, ilnn.Controller)
        assert np.isfinite(first_torque(c, x))
        names.append(c.name)
    return names


if __name__ == "__main__":
    print(" ".join(main()))
