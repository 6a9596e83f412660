"""`ilnn.JointMotors`: the controls it writes give, by MuJoCo's own actuator forces, the torques asked for."""

import doctest
from pathlib import Path

import mujoco
import numpy as np
import pytest

import ilnn
import ilnn._motors

REACHER = ".deps/dm_control-1.0.50/dm_control/suite/reacher.xml"

# A motor with gear 2 and a fixed gain of 3 (torque 6 per ctrl unit, ctrlrange ±1, so ±6 N·m), a plain motor, a
# position servo and an unactuated joint.
MIXED = """<mujoco><worldbody><body><joint name="a" axis="0 1 0"/><geom size="0.1" mass="1"/>
  <body pos="0 0 -0.3"><joint name="b" axis="0 1 0"/><geom size="0.1" mass="1"/>
  <body pos="0 0 -0.3"><joint name="servo" axis="0 1 0"/><geom size="0.1" mass="1"/>
  <body pos="0 0 -0.3"><joint name="free_hinge" axis="0 1 0"/><geom size="0.1" mass="1"/>
  </body></body></body></body></worldbody>
  <actuator>
    <general name="a_motor" joint="a" gear="2" gainprm="3" ctrllimited="true" ctrlrange="-1 1"/>
    <motor name="b_motor" joint="b"/>
    <position name="servo_pos" joint="servo" kp="10"/>
  </actuator></mujoco>"""


def applied_torque(model, data, motors, u):
    """The joint torques MuJoCo's actuators apply after `motors.apply(data, u)` (its `qfrc_actuator`)."""
    clipped = motors.apply(data, u)
    mujoco.mj_forward(model, data)
    return data.qfrc_actuator[motors.dof_adr].copy(), clipped


def test_controls_give_the_torques_by_mujocos_actuator_forces():
    model = mujoco.MjModel.from_xml_string(MIXED)
    data = mujoco.MjData(model)
    motors = ilnn.JointMotors(model, ["a", "b"])
    assert motors.torque_per_ctrl.tolist() == [6.0, 1.0]
    torque, clipped = applied_torque(model, data, motors, [4.5, -2.0])
    assert np.allclose(torque, [4.5, -2.0], rtol=0, atol=1e-12) and clipped == 0
    assert data.ctrl[motors.actuators].tolist() == [0.75, -2.0]
    # Beyond the control range: the torque stops at gear · gain · ctrlrange and the clipping is counted.
    torque, clipped = applied_torque(model, data, motors, [9.0, 1.0])
    assert np.allclose(torque, [6.0, 1.0], rtol=0, atol=1e-12) and clipped == 1
    assert motors.torque_limits[0].tolist() == [-6.0, 6.0] and np.isinf(motors.torque_limits[1]).all()


def test_dm_controls_reacher_gear_005_needs_20_times_the_torque_in_ctrl():
    if not Path(REACHER).exists():
        pytest.skip("the dm_control models are not provisioned (make peers)")
    model = mujoco.MjModel.from_xml_path(REACHER)
    data = mujoco.MjData(model)
    motors = ilnn.JointMotors(model, ["shoulder", "wrist"])
    u = np.array([0.03, -0.02])  # inside ±0.05 N·m
    torque, clipped = applied_torque(model, data, motors, u)
    assert np.allclose(torque, u, rtol=0, atol=1e-12) and clipped == 0
    assert np.allclose(data.ctrl[motors.actuators], u / 0.05, rtol=1e-12)


def test_state_reads_and_writes_the_joints_of_data():
    model = mujoco.MjModel.from_xml_string(MIXED)
    data = mujoco.MjData(model)
    motors = ilnn.JointMotors(model, ["b", "a"])
    motors.set_state(data, [0.1, 0.2, 0.3, 0.4])
    assert data.qpos[motors.qpos_adr].tolist() == [0.1, 0.2] and data.qvel[motors.dof_adr].tolist() == [0.3, 0.4]
    assert data.qpos[[0, 1]].tolist() == [0.2, 0.1]  # "a" is the model's first joint
    out = np.empty(4)
    assert motors.state(data, out=out) is out and out.tolist() == [0.1, 0.2, 0.3, 0.4]
    with pytest.raises(ValueError, match=r"state is \[q, qd\] of 2 joints"):
        motors.set_state(data, [0.0, 0.0])
    with pytest.raises(ValueError, match="the motors take 2 torques"):
        motors.ctrl([1.0])


@pytest.mark.parametrize("joint, message", [
    ("nope", "joint 'nope' is not in the model; its joints are"),
    ("free_hinge", "joint 'free_hinge' has no actuator; add <motor joint=\"free_hinge\""),
    ("servo", "actuator 'servo_pos' on joint 'servo' is not a torque motor"),
])
def test_joints_without_a_torque_motor_are_refused_by_name(joint, message):
    model = mujoco.MjModel.from_xml_string(MIXED)
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace("[", r"\[")):
        ilnn.JointMotors(model, ["a", joint])


def test_the_docstring_example_runs():
    failed, tried = doctest.testmod(ilnn._motors)
    assert tried > 0 and failed == 0
