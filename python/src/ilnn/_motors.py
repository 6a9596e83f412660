"""From the controllers' joint torques to a MuJoCo model's `data.ctrl`, and the state `x = [q, qd]` back.

The controllers give joint torque `u` in N·m (N for a slide joint). MuJoCo's `data.ctrl` is in the actuator's
units: a motor on a joint applies `τ = gear · gain · ctrl` (`gain` = `gainprm[0]`, 1 for `<motor>`), so the
control that gives `u` is `ctrl = u / (gear · gain)`, clipped to `ctrlrange` where the actuator is limited.
This is what `ilnn run`'s plant does each sample; writing `u` into `data.ctrl` directly is
off by the gear (20× on dm_control's reacher, gear 0.05).
"""

from typing import Any, Optional

import numpy as np


class JointMotors:
    """The torque motors of `joints` in a `mujoco.MjModel`: torque to `data.ctrl`, and `x = [q, qd]` from `data`.

    `JointMotors(model, joints)` takes each joint's one actuator: a joint transmission with fixed gain, no bias
    and no activation dynamics (`<motor>`, or `<general>` written so). It raises `ValueError` naming the joint
    for a joint the model lacks, a joint that is not a hinge or slide, one that no actuator drives, and an
    actuator whose `ctrl` is not a torque (a position or velocity servo, a muscle).

    >>> import mujoco, ilnn
    >>> model = mujoco.MjModel.from_xml_path("models/two_link_arm.xml")
    >>> motors = ilnn.JointMotors(model, ["shoulder", "elbow"])
    >>> motors.ctrl([1.0, -0.5])   # gear 1 and no limit that binds: ctrl is the torque
    array([ 1. , -0.5])
    """

    def __init__(self, model: Any, joints: list[str]) -> None:
        import mujoco

        n = len(joints)
        #: The controlled joints, in the controllers' order.
        self.joints = list(joints)
        self.qpos_adr = np.empty(n, dtype=np.intp)
        self.dof_adr = np.empty(n, dtype=np.intp)
        #: The actuator (`ctrl` index) of each joint.
        self.actuators = np.empty(n, dtype=np.intp)
        #: Torque per unit of control, `gear · gain`, N·m per ctrl unit.
        self.torque_per_ctrl = np.empty(n)
        #: `ctrlrange` low and high of each actuator, ±inf where it is not limited.
        self.ctrl_low = np.full(n, -np.inf)
        self.ctrl_high = np.full(n, np.inf)
        hinge_or_slide = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))
        for i, name in enumerate(self.joints):
            j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            if j < 0:
                raise ValueError(f"joint {name!r} is not in the model; its joints are {_names(model)}")
            if int(model.jnt_type[j]) not in hinge_or_slide:
                raise ValueError(f"joint {name!r} is not a hinge or slide joint; only those carry one torque")
            on_joint = [a for a in range(model.nu)
                        if model.actuator_trntype[a] == int(mujoco.mjtTrn.mjTRN_JOINT) and model.actuator_trnid[a, 0] == j]
            if not on_joint:
                raise ValueError(f"joint {name!r} has no actuator; add <motor joint=\"{name}\" gear=\"1\"/> to the model")
            a = on_joint[0]
            if not (model.actuator_gaintype[a] == int(mujoco.mjtGain.mjGAIN_FIXED)
                    and model.actuator_biastype[a] == int(mujoco.mjtBias.mjBIAS_NONE)
                    and model.actuator_dyntype[a] == int(mujoco.mjtDyn.mjDYN_NONE)):
                actuator = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}"
                raise ValueError(
                    f"actuator {actuator!r} on joint {name!r} is not a torque motor (it has a bias or dynamics, as a "
                    f"servo or muscle has), so its ctrl is no torque; replace it with <motor joint=\"{name}\"/>"
                )
            self.qpos_adr[i], self.dof_adr[i], self.actuators[i] = model.jnt_qposadr[j], model.jnt_dofadr[j], a
            self.torque_per_ctrl[i] = model.actuator_gear[a, 0] * model.actuator_gainprm[a, 0]
            if self.torque_per_ctrl[i] == 0.0:
                actuator = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, a) or f"#{a}"
                raise ValueError(f"actuator {actuator!r} on joint {name!r} has gear · gain 0: no torque reaches it")
            if model.actuator_ctrllimited[a]:
                self.ctrl_low[i], self.ctrl_high[i] = model.actuator_ctrlrange[a]

    @property
    def torque_limits(self) -> np.ndarray:
        """`(low, high)` torque of each joint that the control range allows, N·m; ±inf where unlimited."""
        ends = np.stack([self.ctrl_low * self.torque_per_ctrl, self.ctrl_high * self.torque_per_ctrl], axis=1)
        return np.sort(ends, axis=1)

    def ctrl(self, u: Any, out: Optional[np.ndarray] = None) -> np.ndarray:
        """The controls of the actuators that give the joint torques `u`: `clip(u / (gear · gain), ctrlrange)`."""
        u = np.asarray(u, dtype=np.float64)
        if u.shape != self.torque_per_ctrl.shape:
            raise ValueError(f"u has shape {u.shape}; the motors take {len(self.joints)} torques")
        out = np.empty_like(self.torque_per_ctrl) if out is None else out
        np.divide(u, self.torque_per_ctrl, out=out)
        return np.clip(out, self.ctrl_low, self.ctrl_high, out=out)

    def apply(self, data: Any, u: Any) -> int:
        """Write the controls that give the torques `u` into `data.ctrl`; how many were clipped to `ctrlrange`."""
        c = self.ctrl(u)
        data.ctrl[self.actuators] = c
        wanted = np.asarray(u, dtype=np.float64) / self.torque_per_ctrl
        return int(np.count_nonzero(c != wanted))

    def state(self, data: Any, out: Optional[np.ndarray] = None) -> np.ndarray:
        """The controllers' state `x = [q, qd]` of the joints, read from `data.qpos` and `data.qvel`."""
        n = len(self.joints)
        out = np.empty(2 * n) if out is None else out
        out[:n] = data.qpos[self.qpos_adr]
        out[n:] = data.qvel[self.dof_adr]
        return out

    def set_state(self, data: Any, x: Any) -> None:
        """Put the joints at `x = [q, qd]` (the rest of `data` as it is; call `mujoco.mj_forward` after)."""
        x = np.asarray(x, dtype=np.float64)
        n = len(self.joints)
        if x.shape != (2 * n,):
            raise ValueError(f"x has shape {x.shape}; the motors' state is [q, qd] of {n} joints")
        data.qpos[self.qpos_adr] = x[:n]
        data.qvel[self.dof_adr] = x[n:]

    def __repr__(self) -> str:
        return f"JointMotors(joints={self.joints}, torque_per_ctrl={self.torque_per_ctrl.tolist()})"


def _names(model: Any) -> list[str]:
    import mujoco

    return [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in range(model.njnt)]
