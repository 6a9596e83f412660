"""Iterative learning neural network control of MuJoCo arms, from Python.

``Experiment`` runs an experiment file as ``ilnn run`` does. ``Controller(name, ...)`` is any controller of the
registry (``controllers()`` lists them) for your own loop (``begin_trial``, ``control`` per sample,
``end_trial``); ``Ilnn``, ``AdaptiveRbf``, ``Pd``, ``PdIlc`` and ``ComputedTorque`` are the built-in ones as
typed classes. The ilnn project's docs/python.md (in its source, not in this package) covers all of it.
"""

import os
import sys
from typing import Any, Iterator, Optional, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt


def _load_extension() -> None:
    """Import the extension with its own symbols ahead of the process's global ones (`RTLD_DEEPBIND`).

    The extension is linked against the copy of libmujoco 3.17.0 the wheel carries (`ilnn.libs/`, a soname of
    its own, found through the extension's run path). A `mujoco` package of another version loads its own
    library beside it; `RTLD_DEEPBIND` keeps the extension (and that copy) bound to its own MuJoCo functions
    even where a program has put another libmujoco's into the global scope.
    """
    flags = sys.getdlopenflags()
    sys.setdlopenflags(flags | os.RTLD_DEEPBIND)
    try:
        from . import _ilnn  # noqa: F401
    finally:
        sys.setdlopenflags(flags)


_load_extension()

from ._ilnn import (  # noqa: E402  (the extension above must be loaded first)
    AdaptiveRbf,
    ComputedTorque,
    ConfigError,
    Experiment,
    Ilnn,
    Pd,
    PdIlc,
    RunResult,
    RunWarning,
    __version__,
    controllers,
    mujoco_version,
    resume,
)
from ._ilnn import Controller as _Registered  # noqa: E402
from ._motors import JointMotors  # noqa: E402
from . import examples  # noqa: E402  (the shipped files: `ilnn.examples.path(...)` after `import ilnn`)

#: The arrays the controllers take and give: float64 numpy arrays.
Array = npt.NDArray[np.float64]


@runtime_checkable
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

    @property
    def joints(self) -> int:
        """Tracked joints: the state `x = [q, qd]` has twice as many values."""

    @property
    def inputs(self) -> int:
        """Inputs: the length of `u`."""

    @property
    def samples(self) -> int:
        """Control samples per trial `N` (`control` takes `k` in `0..N`)."""

    @property
    def period(self) -> float:
        """Sample period `T`, s."""


#: What `isinstance(obj, ilnn.Controller)` checks: the per-sample protocol and the dimensions.
_PROTOCOL = ("begin_trial", "control", "end_trial", "state", "restore_state")
_DIMENSIONS = ("parameter_count", "joints", "inputs", "samples", "period")


class _ControllerType(type):
    """The metaclass of `Controller`: `isinstance` and `issubclass` check the protocol."""

    def __instancecheck__(cls, obj: Any) -> bool:
        return all(callable(getattr(obj, m, None)) for m in _PROTOCOL) and all(
            hasattr(obj, d) for d in _DIMENSIONS
        )

    def __subclasscheck__(cls, sub: type) -> bool:
        return all(callable(getattr(sub, m, None)) for m in _PROTOCOL) and all(hasattr(sub, d) for d in _DIMENSIONS)


class Controller(metaclass=_ControllerType):
    """Any controller of the registry by its name, and the protocol every controller keeps.

    `Controller(name, settings, q_des, qd_des, period, model=None, joints=None, **settings)` builds the
    controller `name` of `ilnn.controllers()`: `settings` is its section as a dict (`[controller]` for the
    ILNN, `[baselines.<section>]` for a baseline; `None`: every default), used as given; `model` (an MJCF or
    URDF file, its controlled joints `joints`) is the exact model a model-based controller needs.

    `isinstance(obj, ilnn.Controller)` is true of every object with the per-sample protocol (`begin_trial`,
    `control`, `end_trial`, `state`, `restore_state`) and the dimensions (`parameter_count`, `joints`,
    `inputs`, `samples`, `period`): every built-in class, and a controller of your own written to it. For a
    type checker every built-in class is a `Controller`; a controller of your own is one when it subclasses
    `Controller` (its own constructor then applies, and it implements the protocol's methods).
    """

    def __new__(cls, name: str, settings: Optional[dict], q_des: Any, qd_des: Any, period: float,
                model: Any = None, joints: Optional[list] = None, **keywords: Any) -> Any:
        """The registry's controller `name` (an `ilnn._ilnn.Controller`), built from its settings."""
        return _Registered(name, settings, q_des, qd_des, period, model=model, joints=joints, **keywords)

    def __init_subclass__(cls, **keywords: Any) -> None:
        """A controller of your own: its instances are made by its own constructor, not the registry's."""
        super().__init_subclass__(**keywords)
        if "__new__" not in cls.__dict__:
            cls.__new__ = staticmethod(lambda sub, *args, **kwargs: object.__new__(sub))  # type: ignore[method-assign]

    @staticmethod
    def from_experiment(name: str, experiment: Experiment) -> Any:
        """The registry's controller `name` built exactly as `ilnn run --controller <name>` (and `compare`)
        builds it for `experiment`: the ILNN's gains chosen from the model and the sample period, a baseline's
        feedback derived from them, a model-based one on the experiment's model. Its torques are `compare`'s,
        bit for bit; it pickles with the experiment's content."""
        return _Registered.from_experiment(name, experiment)

    begin_trial = _Stepped.begin_trial
    control = _Stepped.control
    end_trial = _Stepped.end_trial
    state = _Stepped.state
    restore_state = _Stepped.restore_state
    parameter_count = _Stepped.parameter_count
    joints = _Stepped.joints
    inputs = _Stepped.inputs
    samples = _Stepped.samples
    period = _Stepped.period

    @property
    def name(self) -> str:
        """Its name in the registry (a controller of your own: its class's name)."""
        return type(self).__name__


def iter_trials(experiment: Experiment, out: Any = None, force: bool = False) -> Iterator[dict[str, Any]]:
    """The trials of `experiment.run(out, force)` as they are run: each trial's row (the dict `on_trial`
    gets), one per `next()`; the run waits for the loop to ask for the next trial. Leaving the loop early
    (`break`) stops the run after the trial it gave last, as `on_trial` returning `False` does; the loop's
    end raises nothing. The run itself works on a thread of its own.

    >>> for row in ilnn.iter_trials(exp):
    ...     if row["max_abs_error"] < 1e-4:
    ...         break
    """
    import queue
    import threading

    rows: "queue.Queue[Any]" = queue.Queue(maxsize=1)
    go_on = threading.Event()
    stop = threading.Event()
    done = object()

    def on_trial(row: dict[str, Any]) -> bool:
        rows.put(row)
        go_on.wait()
        go_on.clear()
        return not stop.is_set()

    def work() -> None:
        try:
            experiment.run(out=out, force=force, on_trial=on_trial)
            rows.put(done)
        except BaseException as e:  # handed to the loop, which raises it
            rows.put(e)

    thread = threading.Thread(target=work, name="ilnn.iter_trials", daemon=True)
    thread.start()
    try:
        while True:
            item = rows.get()
            if item is done:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
            go_on.set()
    finally:
        stop.set()
        go_on.set()
        thread.join()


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
    "ConfigError",
    "Controller",
    "Experiment",
    "Ilnn",
    "JointMotors",
    "Pd",
    "PdIlc",
    "RunResult",
    "RunWarning",
    "__version__",
    "controllers",
    "examples",
    "iter_trials",
    "mujoco_version",
    "resume",
]
