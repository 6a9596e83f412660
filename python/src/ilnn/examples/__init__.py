"""The two-link arm's models and experiment files, shipped in the wheel: the quick start without the source.

>>> import ilnn, ilnn.examples
>>> result = ilnn.Experiment.from_toml(ilnn.examples.path("two_link.toml"), overrides={"trials": 3}).run()

The files are the source tree's `examples/` and `models/` as they are (the experiment files name their models
as `../models/...`, and the same layout is kept here), so every path in them resolves.
"""

from importlib import resources
from pathlib import Path

__all__ = ["names", "path"]

#: The folders of the package's data, as in the source tree.
_FOLDERS = ("examples", "models")


def _root() -> Path:
    return Path(str(resources.files(__name__)))


def names() -> list[str]:
    """Every shipped file by name: the experiment files (`two_link.toml`, ...) and the models
    (`two_link_arm.xml`, ...)."""
    return sorted(p.name for folder in _FOLDERS for p in (_root() / folder).iterdir() if p.is_file())


def path(name: str) -> Path:
    """The shipped file `name` (an experiment file or a model, as `names()` lists them; an experiment file
    also without its `.toml`: `path("two_link")`); `FileNotFoundError` naming the choices when there is none."""
    for candidate_name in (name, f"{name}.toml"):
        for folder in _FOLDERS:
            candidate = _root() / folder / candidate_name
            if candidate.is_file():
                return candidate
    raise FileNotFoundError(f"ilnn.examples has no `{name}`; choose from {', '.join(names())}")
