"""Iterative learning neural network control of MuJoCo arms, from Python.

``Experiment`` runs an experiment file as ``ilnn run`` does. ``Controller(name, ...)`` is any controller of the
registry (``controllers()`` lists them) for your own loop (``begin_trial``, ``control`` per sample,
``end_trial``); ``Ilnn``, ``AdaptiveRbf``, ``Pd``, ``PdIlc`` and ``ComputedTorque`` are the built-in ones as
typed classes. See docs/python.md.
"""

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

__all__ = [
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
