<?xml version="1.0"?>
<!-- A Robotiq 2F-85 two-finger gripper for attaching to an arm by URDF (issue "hard arms", docs/own-arm.md,
     "A gripper on mimic joints"). The link inertials, joint origins, axes and limits are those that
     ROS-Industrial's robotiq_arg2f_85_model publishes; the meshes are left out (two boxes and a cylinder
     stand in for collisions; the dynamics come from <inertial>). One knuckle joint (finger_joint) and five
     joints that follow it by <mimic>, the URDF's way of writing each finger's closed four-bar linkage.
     `make peers` (scripts/fetch_peers.py) attaches it to the Panda's flange and to the xArm7's. -->
<robot name="robotiq_2f85">
  <link name="robotiq_arg2f_base_link">
    <inertial>
      <origin xyz="8.625e-08 -4.6583e-06 0.03145" rpy="0 0 0"/>
      <mass value="0.22652"/>
      <inertia ixx="0.00020005" ixy="-4.2442e-10" ixz="-2.9069e-10" iyy="0.00017832" iyz="-3.4402e-08" izz="0.00013478"/>
    </inertial>
    <collision><origin xyz="0 0 0.03" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.06"/></geometry></collision>
  </link>
  <link name="left_outer_knuckle">
    <inertial>
      <origin xyz="-0.0002 0.0199435877845359 0.0292245259211331" rpy="0 0 0"/>
      <mass value="0.00853198276973456"/>
      <inertia ixx="2.89328108496468e-06" ixy="0" ixz="0" iyy="1.86719750325683e-06" iyz="-1.21858577871576e-06" izz="1.21905238907251e-06"/>
    </inertial>
  </link>
  <link name="left_outer_finger">
    <inertial>
      <origin xyz="0.00030115855001899 0.0373907951953854 -0.0208027427000385" rpy="0 0 0"/>
      <mass value="0.022614240507152"/>
      <inertia ixx="1.52518312458174e-05" ixy="9.76583423954399e-10" ixz="-5.43838577022588e-10" iyy="6.17694243867776e-06" iyz="6.78636130740228e-06" izz="1.16494917907219e-05"/>
    </inertial>
  </link>
  <link name="left_inner_finger">
    <inertial>
      <origin xyz="0.0003 0.0160078233491243 -0.0136945669206257" rpy="0 0 0"/>
      <mass value="0.0104003125914103"/>
      <inertia ixx="2.71909453810972e-06" ixy="0" ixz="0" iyy="7.69100314106116e-07" iyz="6.74715432769696e-07" izz="2.30315190420171e-06"/>
    </inertial>
    <collision><origin xyz="0 0.01 0.02" rpy="0 0 0"/><geometry><box size="0.02 0.01 0.04"/></geometry></collision>
  </link>
  <link name="left_inner_knuckle">
    <inertial>
      <origin xyz="0.000123011831763771 0.0507850843201817 0.00103968640075166" rpy="0 0 0"/>
      <mass value="0.0271177346495152"/>
      <inertia ixx="2.61910379223783e-05" ixy="-2.43616858946494e-07" ixz="-6.37789906117123e-09" iyy="2.8270243746167e-06" iyz="-5.37200748039765e-07" izz="2.83695868220296e-05"/>
    </inertial>
  </link>
  <link name="right_outer_knuckle">
    <inertial>
      <origin xyz="-0.0002 0.0199435877845359 0.0292245259211331" rpy="0 0 0"/>
      <mass value="0.00853198276973456"/>
      <inertia ixx="2.89328108496468e-06" ixy="0" ixz="0" iyy="1.86719750325683e-06" iyz="-1.21858577871576e-06" izz="1.21905238907251e-06"/>
    </inertial>
  </link>
  <link name="right_outer_finger">
    <inertial>
      <origin xyz="0.00030115855001899 0.0373907951953854 -0.0208027427000385" rpy="0 0 0"/>
      <mass value="0.022614240507152"/>
      <inertia ixx="1.52518312458174e-05" ixy="9.76583423954399e-10" ixz="-5.43838577022588e-10" iyy="6.17694243867776e-06" iyz="6.78636130740228e-06" izz="1.16494917907219e-05"/>
    </inertial>
  </link>
  <link name="right_inner_finger">
    <inertial>
      <origin xyz="0.0003 0.0160078233491243 -0.0136945669206257" rpy="0 0 0"/>
      <mass value="0.0104003125914103"/>
      <inertia ixx="2.71909453810972e-06" ixy="0" ixz="0" iyy="7.69100314106116e-07" iyz="6.74715432769696e-07" izz="2.30315190420171e-06"/>
    </inertial>
    <collision><origin xyz="0 0.01 0.02" rpy="0 0 0"/><geometry><box size="0.02 0.01 0.04"/></geometry></collision>
  </link>
  <link name="right_inner_knuckle">
    <inertial>
      <origin xyz="0.000123011831763771 0.0507850843201817 0.00103968640075166" rpy="0 0 0"/>
      <mass value="0.0271177346495152"/>
      <inertia ixx="2.61910379223783e-05" ixy="-2.43616858946494e-07" ixz="-6.37789906117123e-09" iyy="2.8270243746167e-06" iyz="-5.37200748039765e-07" izz="2.83695868220296e-05"/>
    </inertial>
  </link>
  <joint name="finger_joint" type="revolute">
    <origin xyz="0 -0.0306011 0.054904" rpy="0 0 3.141592653589793"/>
    <parent link="robotiq_arg2f_base_link"/>
    <child link="left_outer_knuckle"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8" effort="1000" velocity="2.0"/>
  </joint>
  <joint name="left_outer_finger_joint" type="fixed">
    <origin xyz="0 0.0315 -0.0041" rpy="0 0 0"/>
    <parent link="left_outer_knuckle"/>
    <child link="left_outer_finger"/>
  </joint>
  <joint name="left_inner_knuckle_joint" type="revolute">
    <origin xyz="0 -0.0127 0.06142" rpy="0 0 3.141592653589793"/>
    <parent link="robotiq_arg2f_base_link"/>
    <child link="left_inner_knuckle"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8757" effort="1000" velocity="2.0"/>
    <mimic joint="finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="left_inner_finger_joint" type="revolute">
    <origin xyz="0 0.0061 0.0471" rpy="0 0 0"/>
    <parent link="left_outer_finger"/>
    <child link="left_inner_finger"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8757" upper="0" effort="1000" velocity="2.0"/>
    <mimic joint="finger_joint" multiplier="-1" offset="0"/>
  </joint>
  <joint name="right_outer_knuckle_joint" type="revolute">
    <origin xyz="0 0.0306011 0.054904" rpy="0 0 0"/>
    <parent link="robotiq_arg2f_base_link"/>
    <child link="right_outer_knuckle"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.81" effort="1000" velocity="2.0"/>
    <mimic joint="finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="right_outer_finger_joint" type="fixed">
    <origin xyz="0 0.0315 -0.0041" rpy="0 0 0"/>
    <parent link="right_outer_knuckle"/>
    <child link="right_outer_finger"/>
  </joint>
  <joint name="right_inner_knuckle_joint" type="revolute">
    <origin xyz="0 0.0127 0.06142" rpy="0 0 0"/>
    <parent link="robotiq_arg2f_base_link"/>
    <child link="right_inner_knuckle"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.8757" effort="1000" velocity="2.0"/>
    <mimic joint="finger_joint" multiplier="1" offset="0"/>
  </joint>
  <joint name="right_inner_finger_joint" type="revolute">
    <origin xyz="0 0.0061 0.0471" rpy="0 0 0"/>
    <parent link="right_outer_finger"/>
    <child link="right_inner_finger"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8757" upper="0" effort="1000" velocity="2.0"/>
    <mimic joint="finger_joint" multiplier="-1" offset="0"/>
  </joint>
</robot>
