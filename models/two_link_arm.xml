<!--
  Two-link arm in a vertical (x-z) plane under gravity, driven by torque motors.
  Inertial parameters reproduce p = [2.9, 0.76, 0.87, 3.04, 0.87] of the analytic model (g = 9.8):
    link 1: length 1 m, mass 2.6 kg, centre of mass 0.5 m, inertia about it 0.51 kg m^2
    link 2: mass 1.74 kg, centre of mass 0.5 m, inertia about it 0.325 kg m^2
  Joint axes are -y so that positive angles raise the arm; q = 0 is the arm stretched out along +x.
  1 ms timestep, RK4 integrator (semi-implicit Euler shifts the sampled kinematics by O(T q̈), which a
  learning controller that tracks to 1e-5 rad notices), contacts off, no joint damping or armature.
-->
<mujoco model="two_link_arm">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" gravity="0 0 -9.8" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <visual>
    <quality shadowsize="0"/>
  </visual>
  <worldbody>
    <light name="top" pos="0 -3 3" dir="0 1 -1"/>
    <camera name="side" pos="0.3 -4.5 0.2" xyaxes="1 0 0 0 0 1"/>
    <geom name="base" type="cylinder" size="0.06 0.05" euler="1.5708 0 0" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>
    <body name="link1" pos="0 0 0">
      <joint name="shoulder" type="hinge" axis="0 -1 0"/>
      <inertial pos="0.5 0 0" mass="2.6" diaginertia="0.01 0.51 0.51"/>
      <geom name="link1_geom" type="capsule" fromto="0 0 0 1 0 0" size="0.04" rgba="0.2 0.5 0.8 1" contype="0" conaffinity="0"/>
      <body name="link2" pos="1 0 0">
        <joint name="elbow" type="hinge" axis="0 -1 0"/>
        <inertial pos="0.5 0 0" mass="1.74" diaginertia="0.01 0.325 0.325"/>
        <geom name="link2_geom" type="capsule" fromto="0 0 0 1 0 0" size="0.035" rgba="0.8 0.5 0.2 1" contype="0" conaffinity="0"/>
        <site name="tip" pos="1 0 0" size="0.03"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="shoulder_motor" joint="shoulder" gear="1" ctrllimited="true" ctrlrange="-300 300"/>
    <motor name="elbow_motor" joint="elbow" gear="1" ctrllimited="true" ctrlrange="-300 300"/>
  </actuator>
</mujoco>
