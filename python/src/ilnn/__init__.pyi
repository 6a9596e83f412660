"""Iterative learning neural network control of MuJoCo arms, from Python (the ilnn project's docs/python.md)."""

from os import PathLike
from typing import Any, Callable, Iterator, Optional, Protocol, Union, final

import numpy as np
import numpy.typing as npt

from . import examples as examples

__version__: str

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

Array = npt.NDArray[np.float64]

class ConfigError(ValueError):
    """A setting, an override or an experiment file that is not valid: `key` names the key at fault."""
    key: Optional[str]
    problems: list[tuple[Optional[str], str]]

def controllers() -> list[dict[str, Any]]:
    """The registry's controllers in a comparison's default order: `name`, `section`, `summary`, `task_space`."""

def iter_trials(experiment: "Experiment", out: Optional[Union[str, PathLike[str]]] = None,
                force: bool = False) -> Iterator[dict[str, Any]]:
    """The trials of `experiment.run(out, force)` as they are run, one row per `next()`; leaving the loop early
    stops the run after the trial it gave last."""

def mujoco_version() -> str:
    """The version of the MuJoCo library the extension runs on: the copy the wheel carries (`"3.17.0"`),
    whatever `mujoco` package is installed beside it."""

def resume(out: Union[str, PathLike[str]], trials: Optional[int] = None) -> "RunResult":
    """Continue the run folder `out` from its checkpoint up to `trials` trials in all (default: the
    experiment's), exactly as if it had never stopped, and save it there again (as `ilnn resume`)."""

class RunWarning(UserWarning):
    """A warning about a run (the set-up's, or the run's own: it did not learn, it fell and grew back), issued
    through `warnings.warn` when `Experiment.run` returns; each is also in the summary's `warnings`."""

@final
class Experiment:
    """An experiment file (TOML; its keys: the ilnn project's docs/config.md, or `ilnn validate`), loaded and checked."""

    def __copy__(self) -> "Experiment":
        """An experiment cannot change once loaded: a copy is the object itself."""
    def __deepcopy__(self, _memo: Any) -> "Experiment":
        """An experiment cannot change once loaded: a deep copy is the object itself."""
    @staticmethod
    def from_toml(path: Union[str, PathLike[str]], overrides: Optional[dict[str, Any]] = None,
                  allow_unstable: bool = False) -> "Experiment":
        """Load `path` with `overrides` as `ilnn run --set` gives them (`{"trials": 5, "controller.gamma": [100.0]}`).
        A missing file raises `FileNotFoundError`, bad input `ConfigError` naming the file and the key;
        `allow_unstable` runs given gains that break the sample-rate margin."""
    @staticmethod
    def from_dict(config: dict[str, Any], base: Optional[Union[str, PathLike[str]]] = None,
                  overrides: Optional[dict[str, Any]] = None, allow_unstable: bool = False) -> "Experiment":
        """An experiment from a dict of the experiment file's tables, read as `from_toml` reads a file; its
        relative paths resolve against the folder `base` (default: the working folder)."""
    def run(self, out: Optional[Union[str, PathLike[str]]] = None, force: bool = False,
            on_trial: Optional[Callable[[dict[str, Any]], Optional[bool]]] = None) -> "RunResult":
        """Run the ILNN through every trial; with `out`, save every output as `ilnn run --out` does (a folder that
        exists raises `FileExistsError` unless `force`). Each trial is logged on the `ilnn` logger (`INFO`)
        and given to `on_trial` as a dict (return `False` to stop after it); the run's warnings are issued as
        `RunWarning`."""
    def compare(self, controllers: list[str]) -> dict[str, "RunResult"]:
        """Run each of `controllers` (names of `controllers()`: `"ilnn"`, `"rbf"`, `"pd"`, ...) through the same
        trials."""
    @property
    def trials(self) -> int:
        """Trials in all."""
    @property
    def model(self) -> str:
        """The model file, resolved against the experiment's folder."""
    @property
    def joints(self) -> list[str]:
        """The controlled joints' names, in state order."""

@final
class RunResult:
    """What a run gave: the summary as a dict, the trials and traces as numpy arrays."""

    @property
    def summary(self) -> dict[str, Any]:
        """The summary, in the schema of `summary.json`."""
    @property
    def errors(self) -> Array:
        """`max_abs_error` of every trial, rad."""
    @property
    def final_error(self) -> Optional[float]:
        """`max_abs_error` of the last whole-trajectory trial, rad."""
    @property
    def diverged(self) -> bool:
        """Whether the run diverged."""
    @property
    def trials(self) -> np.recarray[Any, Any]:
        """The per-trial records as a structured (record) array, its fields the columns of `trials.csv`: trial,
        horizon, completed, max_abs_error, rms_error, max_abs_torque, saturated_fraction, max_error_sample,
        sv_clamped, learned_samples, windup_held."""
    def to_pandas(self) -> Any:
        """`trials` as a `pandas.DataFrame` (`ImportError` naming the install when pandas is missing)."""
    @property
    def traces(self) -> dict[int, dict[str, Array]]:
        """The kept traces by trial: q, qd, q_des, qd_des `(samples, joints)`, u `(samples − 1, inputs)`, t."""
    @property
    def state(self) -> Optional[dict[str, Any]]:
        """The learned state as plain data."""
    @property
    def saved_to(self) -> Optional[str]:
        """The folder the run was saved to, if it was."""

class _Stepped(Protocol):
    """The per-sample protocol every controller shares."""

    def begin_trial(self, i: int = 0) -> None:
        """Prepare trial `i` (0-based)."""
    def control(self, k: int, x: Array, out: Optional[Array] = None) -> Array:
        """`u(k)` from `x = [q, qd]` (float64, shape `(2·joints,)`) measured at sample `k`. A wrong dtype raises
        `TypeError`, a wrong shape `ValueError`."""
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

class _ControllerType(type):
    """The metaclass of `Controller`: `isinstance` and `issubclass` check the protocol."""

class Controller(_Stepped):
    """Any controller of the registry by its name (`controllers()` lists them); `isinstance(obj, Controller)` is
    true of every object with the per-sample protocol and the dimensions (every built-in class, and your own)."""

    def __new__(cls, name: str, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                model: Optional[Union[str, PathLike[str]]] = None, joints: Optional[list[str]] = None,
                **keywords: Any) -> "Controller":
        """From its section as a dict (`[controller]`, `[baselines.<section>]`; `None`: every default) and keyword
        arguments, used as given, for the reference at `period` s; `model` is the exact model a model-based
        controller needs."""
    @staticmethod
    def from_experiment(name: str, experiment: "Experiment") -> "Controller":
        """The registry's controller `name` built exactly as `ilnn run --controller <name>` (and `compare`)
        builds it for `experiment`: its torques are `compare`'s, bit for bit."""
    @property
    def name(self) -> str:
        """Its name in the registry (a controller of your own: its class's name)."""

@final
class Ilnn(Controller):
    """The ILNN controller."""

    def __new__(cls, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                inputs: Optional[int] = None, **keywords: Any) -> "Ilnn":
        """From `settings` (the `[controller]` table as a dict, and any keyword arguments: `gamma=[150]`) for the
        reference `q_des`, `qd_des` (float64, `(N + 1, joints)`) at `period` s. Bad settings raise
        `ConfigError` naming the key."""
    @staticmethod
    def from_experiment(experiment: Union["Experiment", str, PathLike[str]],  # type: ignore[override]
                        overrides: Optional[dict[str, Any]] = None) -> "Ilnn":
        """The ILNN exactly as `ilnn run` builds it for `experiment` (an `Experiment`, or a file's path with
        `overrides`): gains and nominal from the model. It pickles with the experiment's content."""
    @staticmethod
    def from_state(settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                   state: dict[str, Any], inputs: Optional[int] = None) -> "Ilnn":
        """An ILNN continuing from a learned `state`."""
    @property
    def q_des(self) -> Array:
        """Desired positions, `(N + 1, joints)`."""
    @property
    def qd_des(self) -> Array:
        """Desired velocities, `(N + 1, joints)`."""
    @property
    def x0(self) -> Array:
        """The initial state of every trial."""

@final
class AdaptiveRbf(Controller):
    """Adaptive RBF neural-network control."""

    def __new__(cls, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                **keywords: Any) -> "AdaptiveRbf":
        """From `[baselines.rbf]` as a dict (and keyword arguments), for the reference at `period` s."""
    @staticmethod
    def from_experiment(experiment: "Experiment") -> "AdaptiveRbf":  # type: ignore[override]
        """Built exactly as `ilnn run --controller rbf` builds it for `experiment` (its settings as run)."""
    @staticmethod
    def from_state(settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                   state: Any) -> "AdaptiveRbf":
        """Built as `AdaptiveRbf(settings, q_des, qd_des, period)`, continuing from a learned `state`."""

@final
class Pd(Controller):
    """PD feedback."""

    def __new__(cls, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                **keywords: Any) -> "Pd":
        """From `[baselines.pd]` as a dict (and keyword arguments: `kp=150`), for the reference at `period` s."""
    @staticmethod
    def from_experiment(experiment: "Experiment") -> "Pd":  # type: ignore[override]
        """Built exactly as `ilnn run --controller pd` builds it for `experiment` (its settings as run)."""
    @staticmethod
    def from_state(settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                   state: Any) -> "Pd":
        """Built as `Pd(settings, q_des, qd_des, period)`, continuing from a learned `state`."""

@final
class PdIlc(Controller):
    """PD-type iterative learning control."""

    def __new__(cls, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                **keywords: Any) -> "PdIlc":
        """From `[baselines.pd_ilc]` as a dict (and keyword arguments), for the reference at `period` s."""
    @staticmethod
    def from_experiment(experiment: "Experiment") -> "PdIlc":  # type: ignore[override]
        """Built exactly as `ilnn run --controller pd-ilc` builds it for `experiment` (its settings as run)."""
    @staticmethod
    def from_state(settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                   state: Any) -> "PdIlc":
        """Built as `PdIlc(settings, q_des, qd_des, period)`, continuing from a learned `state`."""

@final
class ComputedTorque(Controller):
    """Computed torque with MuJoCo's exact model."""

    def __new__(cls, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                model: Union[str, PathLike[str]], joints: Optional[list[str]] = None,
                **keywords: Any) -> "ComputedTorque":
        """From `[baselines.ct]` as a dict (and keyword arguments), around the MuJoCo model file `model`."""
    @staticmethod
    def from_experiment(experiment: "Experiment") -> "ComputedTorque":  # type: ignore[override]
        """Built exactly as `ilnn run --controller ct` builds it for `experiment` (its settings as run)."""

class JointMotors:
    """The torque motors of `joints` in a `mujoco.MjModel`: torque to `data.ctrl`, and `x = [q, qd]` from `data`."""
    joints: list[str]
    qpos_adr: npt.NDArray[np.intp]
    dof_adr: npt.NDArray[np.intp]
    actuators: npt.NDArray[np.intp]
    torque_per_ctrl: Array
    ctrl_low: Array
    ctrl_high: Array
    def __init__(self, model: Any, joints: list[str]) -> None: ...
    @property
    def torque_limits(self) -> Array:
        """`(low, high)` torque of each joint that the control range allows, N·m; ±inf where unlimited."""
    def ctrl(self, u: Any, out: Optional[Array] = None) -> Array:
        """The controls of the actuators that give the joint torques `u`: `clip(u / (gear · gain), ctrlrange)`."""
    def apply(self, data: Any, u: Any) -> int:
        """Write the controls that give the torques `u` into `data.ctrl`; how many were clipped to `ctrlrange`."""
    def state(self, data: Any, out: Optional[Array] = None) -> Array:
        """The controllers' state `x = [q, qd]` of the joints, read from `data.qpos` and `data.qvel`."""
    def set_state(self, data: Any, x: Any) -> None:
        """Put the joints at `x = [q, qd]` (the rest of `data` as it is; call `mujoco.mj_forward` after)."""
