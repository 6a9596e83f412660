"""Every name the stub declares exists, with every method and property it declares, and has a docstring."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import ilnn

STUB = Path(ilnn.__file__).with_name("__init__.pyi")


def test_every_declared_name_exists():
    tree = ast.parse(STUB.read_text())
    classes = [n for n in tree.body if isinstance(n, ast.ClassDef) and not n.name.startswith("_")]
    assert {c.name for c in classes} == {"Experiment", "RunResult", "Ilnn", "AdaptiveRbf", "Pd", "PdIlc",
                                         "ComputedTorque", "Controller", "JointMotors", "ConfigError", "RunWarning"}
    # The stub's other names (the array alias, the shared protocol) exist at runtime too.
    assigned = {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)}
    assert assigned == {"Array", "__all__"} and hasattr(ilnn, "Array") and hasattr(ilnn, "_Stepped")
    for cls in (ilnn.Ilnn, ilnn.Pd, ilnn.Controller):
        for m in ("begin_trial", "control", "end_trial", "state", "restore_state", "parameter_count"):
            assert hasattr(ilnn._Stepped, m) and hasattr(cls, m), (cls, m)
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert functions == {"controllers", "iter_trials", "mujoco_version", "resume"} and ilnn.controllers.__doc__
    assert ilnn.resume.__doc__ and ilnn.iter_trials.__doc__
    assert ilnn.mujoco_version.__doc__
    shared = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "_Stepped")
    for c in classes:
        cls = getattr(ilnn, c.name)
        assert cls.__doc__, c.name
        members = [f.name for f in c.body if isinstance(f, ast.FunctionDef) and f.name != "__init__"]
        if "_Stepped" in [b.id for b in c.bases if isinstance(b, ast.Name)]:
            members += [f.name for f in shared.body if isinstance(f, ast.FunctionDef)]
        for m in members:
            assert hasattr(cls, m), f"{c.name}.{m}"
            assert getattr(cls, m).__doc__, f"{c.name}.{m} has no docstring"
    assert ilnn.__version__ == "0.1.0"


def test_the_stub_passes_mypys_stubtest(tmp_path):
    """`mypy.stubtest` finds no difference between the stub and the runtime (no allowlist)."""
    pytest.importorskip("mypy.stubtest", reason="mypy is pinned in the CPython 3.11 venv only")
    config = Path(__file__).resolve().parents[1] / "stubtest.ini"
    p = subprocess.run([sys.executable, "-m", "mypy.stubtest", "ilnn", "--mypy-config-file", str(config)],
                       cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 0 and "Success: no issues found" in p.stdout, p.stdout + p.stderr
