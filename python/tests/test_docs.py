"""Every code block of docs/python.md runs as written (each in a fresh namespace, from the repository root),
and does what the text around it says."""

import re
from pathlib import Path

import numpy as np
import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "python.md"


def blocks(language: str) -> list[tuple[int, str]]:
    """The fenced blocks of `language` in docs/python.md: (line of the fence, code)."""
    text = DOC.read_text()
    return [(text[:m.start()].count("\n") + 1, m.group(1))
            for m in re.finditer(rf"^```{language}\n(.*?)^```$", text, re.S | re.M)]


def run(block: tuple[int, str]) -> dict:
    line, code = block
    scope: dict = {}
    exec(compile("\n" * line + code, str(DOC), "exec"), scope)
    return scope


def block_with(text: str) -> tuple[int, str]:
    found = [b for b in blocks("python") if text in b[1]]
    assert len(found) == 1, f"{len(found)} python blocks of docs/python.md contain {text!r}"
    return found[0]


def test_the_docs_have_these_python_blocks_and_no_other():
    assert len(blocks("python")) == 3


@pytest.mark.once
def test_the_experiments_block():
    scope = run(block_with("ilnn.Experiment.from_toml"))
    r, results = scope["r"], scope["results"]
    assert len(r.errors) == 20 and r.errors[-1] < 1e-4 and r.summary["first_trial_below"] is not None
    assert r.traces[0]["q"].shape[1] == 2 and r.state is not None
    assert sorted(results) == ["ct", "ilnn", "pd", "pd-ilc", "rbf"]


def test_the_own_loop_block_learns():
    line, code = block_with("ctl = ilnn.Ilnn(settings")
    errors = run((line, code))["errors"]
    # Trial 0 is the feedback alone; the learning takes it to the deadzone's floor ε/Λ = 5e-5/20 = 2.5e-6 rad.
    floor = 5e-5 / 20.0
    assert len(errors) == 5 and errors[0] > 1e-3 and abs(errors[-1] - floor) < 0.05 * floor, errors
    # Without the consistent velocities: stopped at about T·max|q̈_d|/(2Λ) = 0.001·0.2·(2π)²/40 = 2.0e-4.
    plain = code.replace("qd_des[1:] = np.diff(q_des, axis=0) / T", "pass")
    assert plain != code
    errors = run((line, plain))["errors"]
    stall = 0.001 * 0.2 * (2 * np.pi) ** 2 / 40
    assert 0.8 * stall < errors[-1] < 1.1 * stall and errors[-1] > 50 * floor, errors


def test_the_joint_motors_block_gives_the_torques_it_says(tmp_path, monkeypatch):
    # From any folder: the block needs only the wheel (its shipped model), not the source tree.
    monkeypatch.chdir(tmp_path)
    scope = run(block_with("ilnn.JointMotors(model"))
    data, motors = scope["data"], scope["motors"]
    assert np.allclose(data.ctrl, [0.6, -0.4], rtol=0, atol=1e-15)
    assert np.allclose(data.qfrc_actuator[motors.dof_adr], [30.0, -20.0], rtol=0, atol=1e-12)
    assert np.allclose(motors.torque_limits, [[-300.0, 300.0], [-300.0, 300.0]], rtol=1e-12)
    assert scope["clipped"] == 0 and scope["x"].shape == (4,)


def test_the_install_block_names_the_wheel_make_python_built():
    (_, code), = blocks("sh")
    named = set(re.findall(r"\.deps/wheels-built/(ilnn-\S+\.whl)", code))
    built = {p.name for p in Path(".deps/wheels-built").glob("ilnn-*.whl")}
    if not built:
        pytest.skip("no wheel in .deps/wheels-built (the package was installed another way)")
    assert named == built, (named, built)
