"""Iterative learning neural network control of MuJoCo arms, from Python (docs/python.md)."""

from os import PathLike
from typing import Any, Optional, Union

import numpy as np
import numpy.typing as npt

__version__: str

Array = npt.NDArray[np.float64]

def controllers() -> list[dict[str, Any]]:
    """The registry's controllers in a comparison's default order: `name`, `section`, `summary`, `task_space`."""

class Experiment:
    """An experiment file (TOML, docs/config.md), loaded and checked."""

    @staticmethod
    def from_toml(path: Union[str, PathLike[str]], overrides: Optional[dict[str, Any]] = None,
                  allow_unstable: bool = False) -> "Experiment":
        """Load `path` with `overrides` as `ilnn run --set` gives them (`{"trials": 5, "controller.gamma": [100.0]}`).
        A missing file raises `FileNotFoundError`, bad input `ValueError` naming the file and the key;
        `allow_unstable` runs given gains that break the sample-rate margin."""
    def run(self, out: Optional[Union[str, PathLike[str]]] = None, force: bool = False) -> "RunResult":
        """Run the ILNN through every trial; with `out`, save every output as `ilnn run --out` does (a folder that
        exists raises `FileExistsError` unless `force`)."""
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
    def trials(self) -> dict[str, np.ndarray]:
        """The columns of `trials.csv` as arrays: trial, horizon, completed, max_abs_error, rms_error,
        max_abs_torque, saturated_fraction."""
    @property
    def traces(self) -> dict[int, dict[str, Array]]:
        """The kept traces by trial: q, qd, q_des, qd_des `(samples, joints)`, u `(samples − 1, inputs)`, t."""
    @property
    def state(self) -> Optional[dict[str, Any]]:
        """The learned state as plain data."""
    @property
    def saved_to(self) -> Optional[str]:
        """The folder the run was saved to, if it was."""

class _Stepped:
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

class Ilnn(_Stepped):
    """The ILNN controller."""

    def __init__(self, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                 inputs: Optional[int] = None) -> None:
        """From `settings` (the `[controller]` table as a dict) for the reference `q_des`, `qd_des` (float64,
        `(N + 1, joints)`) at `period` s. Bad settings raise `ValueError` naming the key."""
    @staticmethod
    def from_experiment(path: str, overrides: Optional[dict[str, Any]] = None) -> "Ilnn":
        """The ILNN exactly as `ilnn run <path>` builds it (gains and nominal from the model)."""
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
    @property
    def samples(self) -> int:
        """Control samples per trial `N`."""
    @property
    def period(self) -> float:
        """Sample period `T`, s."""

class AdaptiveRbf(_Stepped):
    """Adaptive RBF neural-network control."""

    def __init__(self, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float) -> None:
        """From `[baselines.rbf]` as a dict, for the reference at `period` s."""
    @staticmethod
    def from_state(settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                   state: Any) -> "AdaptiveRbf":
        """Built as `AdaptiveRbf(settings, q_des, qd_des, period)`, continuing from a learned `state`."""

class Pd(_Stepped):
    """PD feedback."""

    def __init__(self, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float) -> None:
        """From `[baselines.pd]` as a dict, for the reference at `period` s."""
    @staticmethod
    def from_state(settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                   state: Any) -> "Pd":
        """Built as `Pd(settings, q_des, qd_des, period)`, continuing from a learned `state`."""

class PdIlc(_Stepped):
    """PD-type iterative learning control."""

    def __init__(self, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float) -> None:
        """From `[baselines.pd_ilc]` as a dict, for the reference at `period` s."""
    @staticmethod
    def from_state(settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                   state: Any) -> "PdIlc":
        """Built as `PdIlc(settings, q_des, qd_des, period)`, continuing from a learned `state`."""

class ComputedTorque(_Stepped):
    """Computed torque with MuJoCo's exact model."""

    def __init__(self, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float, model: str,
                 joints: Optional[list[str]] = None) -> None:
        """From `[baselines.ct]` as a dict, around the MuJoCo model file `model`."""

class Controller(_Stepped):
    """Any controller of the registry by its name (`controllers()` lists them)."""

    def __init__(self, name: str, settings: Optional[dict[str, Any]], q_des: Array, qd_des: Array, period: float,
                 model: Optional[str] = None, joints: Optional[list[str]] = None) -> None:
        """From its section as a dict (`[controller]`, `[baselines.<section>]`; `None`: every default), used as
        given, for the reference at `period` s; `model` is the exact model a model-based controller needs."""
    @property
    def name(self) -> str:
        """Its name in the registry."""
