"""Drive the ILNN from your own MuJoCo-Python loop: `mujoco.mj_step` is called here, `ctl.control` each sample.

    python python/examples/mujoco_loop.py                              # the demo arm, as `ilnn run` runs it
    python python/examples/mujoco_loop.py examples/peers/reacher.toml  # dm_control's reacher, same loop

`Ilnn.from_experiment` builds the controller exactly as `ilnn run` does (gains chosen from the model and the
sample period, the nominal from the model along the reference); the loop below does what `ilnn run`'s plant
does: every trial starts from `mj_resetData` with the controlled joints at `x0`, each torque becomes
`ctrl = u / gear` clipped to `ctrlrange` (`ilnn.JointMotors`) and is held for `period / timestep` MuJoCo
steps. So the per-trial
errors equal `ilnn run`'s (python/tests/test_mujoco_loop.py checks them to 1e-12).
"""

import sys

import mujoco
import numpy as np

import ilnn


def run(model_path: str, joints: list[str], ctl: "ilnn.Ilnn", trials: int) -> np.ndarray:
    """`trials` trials of `ctl` on the MuJoCo model at `model_path`; the max error `max_k max_j |q_des − q|`
    of each trial, rad."""
    model = mujoco.MjModel.from_xml_path(model_path)
    data = mujoco.MjData(model)
    motors = ilnn.JointMotors(model, joints)  # torque -> data.ctrl (gear, ctrlrange); x = [q, qd] from data
    substeps = round(ctl.period / model.opt.timestep)
    q_des, x0, n = ctl.q_des, ctl.x0, len(joints)
    x = np.empty(2 * n)
    errors = np.empty(trials)
    for i in range(trials):
        mujoco.mj_resetData(model, data)
        motors.set_state(data, x0)
        mujoco.mj_forward(model, data)
        ctl.begin_trial(i)
        worst = 0.0
        for k in range(ctl.samples + 1):
            motors.state(data, out=x)
            worst = max(worst, float(np.max(np.abs(q_des[k] - x[:n]))))
            if k == ctl.samples:
                break
            motors.apply(data, ctl.control(k, x))  # ctrl = u / gear, clipped to ctrlrange
            for _ in range(substeps):
                mujoco.mj_step(model, data)
        ctl.end_trial(ctl.samples, x)
        errors[i] = worst
    return errors


def main(experiment: str = "examples/two_link.toml", trials: int = 10) -> None:
    exp = ilnn.Experiment.from_toml(experiment)
    model, joints = exp.model, exp.joints
    ctl = ilnn.Ilnn.from_experiment(experiment)
    errors = run(model, joints, ctl, trials)
    for i, e in enumerate(errors):
        print(f"trial {i:3d}: max error {e:.4e} rad")


if __name__ == "__main__":
    main(*sys.argv[1:2])
