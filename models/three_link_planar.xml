<!--
  Three-link planar arm in the vertical x-z plane under gravity, torque motors, RK4 at 1 ms, contacts off.
  Links 0.6, 0.5, 0.4 m of 2.0, 1.5, 1.0 kg (centres of mass at mid-link, inertia of a thin rod plus a little),
  joint damping 0.5, 0.4, 0.3 N m s/rad. Joint axes -y: positive angles raise the arm. The site `tip` is the
  end effector: with three joints for a 2D position it has one redundant degree of freedom.
-->
<mujoco model="three_link_planar">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" gravity="0 0 -9.81" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
  </visual>
  <worldbody>
    <light name="top" pos="0 -3 3" dir="0 1 -1"/>
    <camera name="side" pos="0.6 -4 0.3" xyaxes="1 0 0 0 0 1"/>
    <geom name="base" type="cylinder" size="0.05 0.04" euler="1.5708 0 0" rgba="0.3 0.3 0.3 1" contype="0" conaffinity="0"/>
    <body name="link1">
      <joint name="j1" type="hinge" axis="0 -1 0" damping="0.5"/>
      <inertial pos="0.3 0 0" mass="2.0" diaginertia="0.005 0.065 0.065"/>
      <geom type="capsule" fromto="0 0 0 0.6 0 0" size="0.035" rgba="0.2 0.5 0.8 1" contype="0" conaffinity="0"/>
      <body name="link2" pos="0.6 0 0">
        <joint name="j2" type="hinge" axis="0 -1 0" damping="0.4"/>
        <inertial pos="0.25 0 0" mass="1.5" diaginertia="0.003 0.035 0.035"/>
        <geom type="capsule" fromto="0 0 0 0.5 0 0" size="0.03" rgba="0.8 0.5 0.2 1" contype="0" conaffinity="0"/>
        <body name="link3" pos="0.5 0 0">
          <joint name="j3" type="hinge" axis="0 -1 0" damping="0.3"/>
          <inertial pos="0.2 0 0" mass="1.0" diaginertia="0.002 0.016 0.016"/>
          <geom type="capsule" fromto="0 0 0 0.4 0 0" size="0.025" rgba="0.3 0.7 0.3 1" contype="0" conaffinity="0"/>
          <site name="tip" pos="0.4 0 0" size="0.02"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" joint="j1" gear="1" ctrllimited="true" ctrlrange="-150 150"/>
    <motor name="m2" joint="j2" gear="1" ctrllimited="true" ctrlrange="-100 100"/>
    <motor name="m3" joint="j3" gear="1" ctrllimited="true" ctrlrange="-60 60"/>
  </actuator>
</mujoco>
