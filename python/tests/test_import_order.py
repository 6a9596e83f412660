"""`mujoco` (whatever its version) and `ilnn` in one process, imported in either order: each runs on its own
libmujoco, the user's `mujoco` on the library of its package, ilnn on the copy its wheel carries."""

import subprocess
import sys

import pytest

SCRIPT = """
import numpy as np
{first}
{second}
m = mujoco.MjModel.from_xml_path("models/two_link_arm.xml")
d = mujoco.MjData(m)
ctl = ilnn.Ilnn.from_experiment("examples/two_link.toml")
x = np.concatenate([d.qpos, d.qvel])
d.ctrl[:] = ctl.control(0, x)
mujoco.mj_step(m, d)
assert mujoco.mj_versionString() == mujoco.__version__, (mujoco.mj_versionString(), mujoco.__version__)
assert ilnn.mujoco_version() == "3.17.0", ilnn.mujoco_version()
print("ok", mujoco.__version__, d.qpos[0])
"""

#: A program that has put the user's libmujoco into the global scope (as an application linked against
#: MuJoCo that embeds Python does) before ilnn is imported: ilnn's errors are still its own library's.
GLOBAL = """
import ctypes, glob, os, sys
import mujoco
lib = sorted(glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco.so.*")))[0]
ctypes.CDLL(lib, mode=os.RTLD_GLOBAL | os.RTLD_NOW)
import ilnn
r = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 3}).run()
print(" ".join(repr(float(e)) for e in r.errors))
"""

ALONE = """
import ilnn
r = ilnn.Experiment.from_toml("examples/two_link.toml", overrides={"trials": 3}).run()
print(" ".join(repr(float(e)) for e in r.errors))
"""


def python(code: str) -> str:
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return p.stdout


@pytest.mark.parametrize("order", [("import mujoco", "import ilnn"), ("import ilnn", "import mujoco")])
def test_both_import_orders_work(order):
    assert python(SCRIPT.format(first=order[0], second=order[1])).startswith("ok")


def test_a_libmujoco_in_the_global_scope_does_not_take_over_ilnns():
    alone = python(ALONE)
    assert python(GLOBAL) == alone
    assert len(alone.split()) == 3
