<!--
  A 7-joint serial arm of our own (proportions and masses close to a 7-DoF collaborative arm): alternating
  yaw (z) and pitch (y) hinges, 0.333 m base, 0.316 m upper arm, 0.384 m forearm, 0.107 m flange;
  link masses 4.0, 4.0, 3.0, 3.0, 2.0, 1.5, 0.5 kg; joint damping 2.0 ... 0.2 N m s/rad and rotor armature;
  torque motors limited to 87 N m (joints 1-4) and 12 N m (joints 5-7). RK4 at 1 ms, gravity, contacts off.
  Simple capsule geometry. The site `tip` is the flange.
-->
<mujoco model="seven_dof_arm">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" gravity="0 0 -9.81" integrator="RK4">
    <flag contact="disable"/>
  </option>
  <visual>
    <quality shadowsize="0" offsamples="0"/>
  </visual>
  <default>
    <geom contype="0" conaffinity="0" rgba="0.85 0.85 0.9 1"/>
  </default>
  <worldbody>
    <light name="top" pos="0 -3 3" dir="0 1 -1"/>
    <camera name="side" pos="0.2 -3 0.8" xyaxes="1 0 0 0 0 1"/>
    <geom name="base" type="cylinder" size="0.08 0.05" pos="0 0 0.05" rgba="0.3 0.3 0.3 1"/>
    <body name="link1" pos="0 0 0.1">
      <joint name="j1" type="hinge" axis="0 0 1" damping="2.0" armature="0.1"/>
      <inertial pos="0 0 0.12" mass="4.0" diaginertia="0.07 0.07 0.01"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.233" size="0.06"/>
      <body name="link2" pos="0 0 0.233">
        <joint name="j2" type="hinge" axis="0 1 0" damping="2.0" armature="0.1"/>
        <inertial pos="0 0 0.1" mass="4.0" diaginertia="0.05 0.05 0.01"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.16" size="0.055"/>
        <body name="link3" pos="0 0 0.16">
          <joint name="j3" type="hinge" axis="0 0 1" damping="1.5" armature="0.05"/>
          <inertial pos="0 0 0.08" mass="3.0" diaginertia="0.03 0.03 0.008"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.156" size="0.05"/>
          <body name="link4" pos="0 0 0.156">
            <joint name="j4" type="hinge" axis="0 1 0" damping="1.5" armature="0.05"/>
            <inertial pos="0 0 0.1" mass="3.0" diaginertia="0.03 0.03 0.006"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.192" size="0.05"/>
            <body name="link5" pos="0 0 0.192">
              <joint name="j5" type="hinge" axis="0 0 1" damping="1.0" armature="0.02"/>
              <inertial pos="0 0 0.09" mass="2.0" diaginertia="0.02 0.02 0.004"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.192" size="0.045"/>
              <body name="link6" pos="0 0 0.192">
                <joint name="j6" type="hinge" axis="0 1 0" damping="0.5" armature="0.02"/>
                <inertial pos="0 0 0.04" mass="1.5" diaginertia="0.005 0.005 0.002"/>
                <geom type="capsule" fromto="0 0 0 0 0 0.088" size="0.04"/>
                <body name="link7" pos="0 0 0.088">
                  <joint name="j7" type="hinge" axis="0 0 1" damping="0.2" armature="0.01"/>
                  <inertial pos="0 0 0.05" mass="0.5" diaginertia="0.001 0.001 0.0005"/>
                  <geom type="capsule" fromto="0 0 0 0 0 0.107" size="0.035" rgba="0.8 0.5 0.2 1"/>
                  <site name="tip" pos="0 0 0.107" size="0.02"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" joint="j1" ctrllimited="true" ctrlrange="-87 87"/>
    <motor name="m2" joint="j2" ctrllimited="true" ctrlrange="-87 87"/>
    <motor name="m3" joint="j3" ctrllimited="true" ctrlrange="-87 87"/>
    <motor name="m4" joint="j4" ctrllimited="true" ctrlrange="-87 87"/>
    <motor name="m5" joint="j5" ctrllimited="true" ctrlrange="-12 12"/>
    <motor name="m6" joint="j6" ctrllimited="true" ctrlrange="-12 12"/>
    <motor name="m7" joint="j7" ctrllimited="true" ctrlrange="-12 12"/>
  </actuator>
</mujoco>
