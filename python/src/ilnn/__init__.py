"""Iterative learning neural network control of MuJoCo arms, from Python.

``Experiment`` runs an experiment file as ``ilnn run`` does. ``Controller(name, ...)`` is any controller of the
registry (``controllers()`` lists them) for your own loop (``begin_trial``, ``control`` per sample,
``end_trial``); ``Ilnn``, ``AdaptiveRbf``, ``Pd``, ``PdIlc`` and ``ComputedTorque`` are the built-in ones as
typed classes. See docs/python.md.
"""

from typing import Any, Optional, Protocol

import numpy as np
import numpy.typing as npt

from ._ilnn import (
    AdaptiveRbf,
    ComputedTorque,
    Controller,
    Experiment,
    Ilnn,
    Pd,
    PdIlc,
    RunResult,
    __version__,
    controllers,
)

#: The arrays the controllers take and give: float64 numpy arrays.
Array = npt.NDArray[np.float64]


class _Stepped(Protocol):
    """The per-sample protocol every controller shares (each controller class has these methods)."""

    def begin_trial(self, i: int = 0) -> None:
        """Prepare trial `i` (0-based)."""

    def control(self, k: int, x: Array, out: Optional[Array] = None) -> Array:
        """`u(k)` from `x = [q, qd]` measured at sample `k`."""

    def end_trial(self, k_end: int, x_end: Array) -> dict[str, Any]:
        """Finish the trial with the last measured sample and its state; the trial's notes."""

    def state(self) -> Optional[dict[str, Any]]:
        """The learned state as plain data, or None if it learns nothing."""

    def restore_state(self, state: dict[str, Any]) -> None:
        """Restore a state `state()` gave."""

    @property
    def parameter_count(self) -> int:
        """Learned parameters."""


def _restore(factory: Any, args: tuple, kwargs: dict, state: Any) -> Any:
    """A controller made again for `pickle` and `copy`: `factory(*args, **kwargs)`, its learned state restored."""
    controller = factory(*args, **kwargs)
    if state is not None:
        controller.restore_state(state)
    return controller


__all__ = [
    "Array",
    "AdaptiveRbf",
    "ComputedTorque",
    "Controller",
    "Experiment",
    "Ilnn",
    "Pd",
    "PdIlc",
    "RunResult",
    "__version__",
    "controllers",
]
