"""Drive the ILNN from your own MuJoCo-Python loop: `mujoco.mj_step` is called here, `ctl.control` each sample.

    python python/examples/mujoco_loop.py                              # the demo arm, as `ilnn run` runs it
    python python/examples/mujoco_loop.py examples/peers/reacher.toml  # dm_control's reacher, same loop

`Ilnn.from_experiment` builds the controller exactly as `ilnn run` does (gains chosen from the model and the
sample period, the nominal from the model along the reference); the loop below does what `ilnn run`'s plant
does: every trial starts from `mj_resetData` with the controlled joints at `x0`, each torque becomes
`ctrl = u / gear` clipped to `ctrlrange` and is held for `period / timestep` MuJoCo steps. So the per-trial
errors equal `ilnn run`'s (python/tests/test_mujoco_loop.py checks them to 1e-12).
"""

import sys

import mujoco
import numpy as np

import ilnn


def controlled(model: mujoco.MjModel, joints: list[str]):
    """qpos and dof addresses of `joints`, and for each its motor's actuator id, gear and ctrlrange."""
    out = []
    for name in joints:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        a = next(i for i in range(model.nu) if model.actuator_trnid[i, 0] == j)
        limited = model.actuator_ctrllimited[a]
        out.append((model.jnt_qposadr[j], model.jnt_dofadr[j], a, model.actuator_gear[a, 0],
                    model.actuator_ctrlrange[a] if limited else None))
    return out


def run(model_path: str, joints: list[str], ctl: "ilnn.Ilnn", trials: int) -> np.ndarray:
    """`trials` trials of `ctl` on the MuJoCo model at `model_path`; the max error `max_k max_j |q_des − q|`
    of each trial, rad."""
    model = mujoco.MjModel.from_xml_path(model_path)
    data = mujoco.MjData(model)
    cj = controlled(model, joints)
    n = len(cj)
    substeps = round(ctl.period / model.opt.timestep)
    q_des, x0 = ctl.q_des, ctl.x0
    x = np.empty(2 * n)
    errors = np.empty(trials)
    for i in range(trials):
        mujoco.mj_resetData(model, data)
        for j, (qa, da, _, _, _) in enumerate(cj):
            data.qpos[qa], data.qvel[da] = x0[j], x0[n + j]
        mujoco.mj_forward(model, data)
        ctl.begin_trial(i)
        worst = 0.0
        for k in range(ctl.samples + 1):
            for j, (qa, da, _, _, _) in enumerate(cj):
                x[j], x[n + j] = data.qpos[qa], data.qvel[da]
            worst = max(worst, float(np.max(np.abs(q_des[k] - x[:n]))))
            if k == ctl.samples:
                break
            u = ctl.control(k, x)
            for j, (_, _, a, gear, rng) in enumerate(cj):
                c = u[j] / gear
                data.ctrl[a] = c if rng is None else min(max(c, rng[0]), rng[1])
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
