"""The wheel runs the quick start on its own, from a folder that is not the source tree: the shipped two-link
files (`ilnn.examples`) and `python -m ilnn` over the same library."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ilnn
import ilnn.examples

ROOT = Path(__file__).resolve().parents[2]


def cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "ilnn", *map(str, args)], cwd=cwd, capture_output=True, text=True)


def test_the_shipped_examples_are_the_source_trees_files():
    package = Path(ilnn.__file__).parent
    assert package != ROOT / "python" / "src" / "ilnn", "the installed wheel, not the source"
    assert ilnn.examples.path("two_link.toml") == package / "examples" / "examples" / "two_link.toml"
    assert not ilnn.examples.path("two_link.toml").is_symlink()
    # An experiment file by its name alone, as the docs call it (`two_link`); a model keeps its extension.
    assert ilnn.examples.path("two_link") == ilnn.examples.path("two_link.toml")
    with pytest.raises(FileNotFoundError, match="two_link.toml"):
        ilnn.examples.path("two_link_arm")
    assert {"two_link.toml", "two_link_segmental.toml", "analytic_two_link.toml", "liu_rbf.toml",
            "two_link_arm.xml", "two_link_arm.urdf", "two_link_arm_liu.xml"} == set(ilnn.examples.names())
    for name in ilnn.examples.names():
        folder = "models" if name.startswith("two_link_arm") else "examples"
        assert ilnn.examples.path(name).read_bytes() == (ROOT / folder / name).read_bytes(), name
    with pytest.raises(FileNotFoundError, match="choose from .*two_link.toml"):
        ilnn.examples.path("nope.toml")


def test_python_m_ilnn_runs_validates_compares_and_inspects_outside_the_source_tree(tmp_path):
    demo = ilnn.examples.path("two_link.toml")
    p = cli("validate", demo, cwd=tmp_path)
    assert p.returncode == 0 and "gains" in p.stdout.lower(), p.stdout + p.stderr
    p = cli("run", demo, "--out", "run", "--set", "trials=4", "--quiet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    # The same library as the package: the command's errors are the Python API's, bit for bit.
    errors = ilnn.Experiment.from_toml(demo, overrides={"trials": 4}).run().errors
    assert summary["final_max_abs_error"] == errors[-1] and errors[-1] < errors[0]
    p = cli("compare", demo, "--controllers", "ilnn,pd", "--trials", "2", "--out", "cmp", cwd=tmp_path)
    assert p.returncode == 0 and (tmp_path / "cmp").is_dir(), p.stderr
    p = cli("inspect", ilnn.examples.path("two_link_arm.xml"), cwd=tmp_path)
    assert p.returncode == 0 and "shoulder" in p.stdout and "elbow" in p.stdout, p.stdout + p.stderr
    # Bad input: the command's one-line error and exit 2; the help exits 0.
    p = cli("run", tmp_path / "none.toml", "--out", "x", cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.startswith("error:") and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert cli("--help", cwd=tmp_path).returncode == 0
    assert cli("bench", cwd=tmp_path).returncode == 2
    assert np.isfinite(errors).all()
