<?xml version="1.0"?>
<!--
Schunk WSG 50-110 parallel-jaw gripper (thesis' simulation hand), primitive collision geometry.
Dimension sources: pybullet_data/gripper/wsg50_one_motor_gripper_new_free_base.sdf and the
bounding boxes of its meshes WSG50_110.stl (housing 146 x 50 x 72.5 mm), GUIDE_WSG50_110.stl
and WSG-FMF.stl (finger 23 x 30 x 73 mm); jaw stroke 2 x 55 mm = 110 mm (Schunk WSG 50-110
data sheet).
Frames: the root link "base_link" is the wrist frame, at the centre of the housing's mounting
face. Approach axis = +z (fingers point along +z). The jaws close along the x axis: the left
finger (at -x) moves towards +x, the right finger (at +x, frame rotated pi about z) towards -x.
Joint value q per jaw: opening width between the finger pads = 0.104 - 2 q
(q = -0.003: 110 mm open, q = 0.052: closed). The right jaw mimics the left one
(one DoA "width"); FK treats both as independent joints.
Palm frame "palm": centre of the housing's top face (z = 72.5 mm), between the jaws.
-->
<robot name="wsg50">
  <link name="base_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1.2"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.03625" rpy="0 0 0"/><geometry><box size="0.146 0.05 0.0725"/></geometry></collision>
    <visual><origin xyz="0 0 0.03625" rpy="0 0 0"/><geometry><box size="0.146 0.05 0.0725"/></geometry></visual>
  </link>
  <link name="palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="palm_joint" type="fixed">
    <parent link="base_link"/>
    <child link="palm"/>
    <origin xyz="0 0 0.0725" rpy="0 0 0"/>
  </joint>
  <link name="left_finger">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="-0.009 0 0.01825" rpy="0 0 0"/><geometry><box size="0.018 0.03 0.0365"/></geometry></collision>
    <visual><origin xyz="-0.009 0 0.01825" rpy="0 0 0"/><geometry><box size="0.018 0.03 0.0365"/></geometry></visual>
    <collision><origin xyz="-0.0085 0 0.057" rpy="0 0 0"/><geometry><box size="0.023 0.03 0.073"/></geometry></collision>
    <visual><origin xyz="-0.0085 0 0.057" rpy="0 0 0"/><geometry><box size="0.023 0.03 0.073"/></geometry></visual>
  </link>
  <joint name="left_finger_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="left_finger"/>
    <origin xyz="-0.055 0 0.06" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.003" upper="0.052" effort="10" velocity="2"/>
  </joint>
  <link name="left_fingertip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="left_fingertip_joint" type="fixed">
    <parent link="left_finger"/>
    <child link="left_fingertip"/>
    <origin xyz="0.003 0 0.0935" rpy="0 0 0"/>
  </joint>
  <link name="right_finger">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="-0.009 0 0.01825" rpy="0 0 0"/><geometry><box size="0.018 0.03 0.0365"/></geometry></collision>
    <visual><origin xyz="-0.009 0 0.01825" rpy="0 0 0"/><geometry><box size="0.018 0.03 0.0365"/></geometry></visual>
    <collision><origin xyz="-0.0085 0 0.057" rpy="0 0 0"/><geometry><box size="0.023 0.03 0.073"/></geometry></collision>
    <visual><origin xyz="-0.0085 0 0.057" rpy="0 0 0"/><geometry><box size="0.023 0.03 0.073"/></geometry></visual>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="base_link"/>
    <child link="right_finger"/>
    <origin xyz="0.055 0 0.06" rpy="0 0 3.14159"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.003" upper="0.052" effort="10" velocity="2"/>
    <mimic joint="left_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="right_fingertip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="right_fingertip_joint" type="fixed">
    <parent link="right_finger"/>
    <child link="right_fingertip"/>
    <origin xyz="0.003 0 0.0935" rpy="0 0 0"/>
  </joint>
</robot>
