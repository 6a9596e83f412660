"""The public protocol `ilnn.Controller` as a type: a user's typed script (typed_user.py) passes
`mypy --strict` with every built-in controller, the registry's, and one of the user's own passed as an
`ilnn.Controller`, and runs."""

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).with_name("typed_user.py")


def test_a_typed_users_script_passes_mypy_strict(tmp_path):
    pytest.importorskip("mypy", reason="mypy is pinned in the CPython 3.11 venv only")
    p = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental", str(SCRIPT)],
                       cwd=tmp_path, capture_output=True, text=True)
    assert p.returncode == 0 and "Success: no issues found" in p.stdout, p.stdout + p.stderr


def test_the_typed_script_runs_and_names_each_controller():
    p = subprocess.run([sys.executable, str(SCRIPT)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["ilnn", "ilnn", "pd", "pd-ilc", "rbf", "ct", "pd", "noilc", "Hold"], p.stdout
