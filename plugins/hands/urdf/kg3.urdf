<?xml version="1.0"?>
<!--
Kinova KG-3 three-finger gripper (as on the Jaco 2 arm), primitive collision geometry.
Dimension sources (approximate, rounded): Kinova KG-3 gripper specifications and the Kinova
"kinova_description" Jaco 3-finger URDF (j2n6s300: proximal phalanx ~44 mm, distal ~40 mm,
finger bases on a ring of ~35 mm radius below the palm surface); palm modelled as a
cylinder of 45 mm radius, 80 mm tall. Joint ranges: proximal -0.4..1.3 rad, distal 0..1.2 rad
(the real distal joint is passive/underactuated).
Frames: root link "base" = wrist frame (centre of the mounting face). Approach axis = +z
(fingers extend along +z from the palm surface at z = 80 mm). Two fingers (finger_1 at
y = +25 mm, finger_2 at y = -25 mm) sit at x = +30 mm and close towards -x; the thumb
(finger_3 at x = -30 mm, frame rotated pi about z) closes towards +x. Each finger flexes about
its local -y axis, so a positive joint value moves the tip towards the palm's z axis.
Coupling: one DoA per finger drives proximal and distal joints (synergy map, not mimic).
Palm frame "palm": centre of the palm surface, axes of the wrist frame.
-->
<robot name="kg3">
  <link name="base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.6"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.08"/></geometry></collision>
    <visual><origin xyz="0 0 0.04" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.08"/></geometry></visual>
  </link>
  <link name="palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 -0.002" rpy="0 0 0"/><geometry><box size="0.07 0.07 0.004"/></geometry></collision>
    <visual><origin xyz="0 0 -0.002" rpy="0 0 0"/><geometry><box size="0.07 0.07 0.004"/></geometry></visual>
  </link>
  <joint name="palm_joint" type="fixed">
    <parent link="base"/>
    <child link="palm"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
  </joint>
  <link name="finger_1_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.022" rpy="0 0 0"/><geometry><box size="0.016 0.02 0.044"/></geometry></collision>
    <visual><origin xyz="0 0 0.022" rpy="0 0 0"/><geometry><box size="0.016 0.02 0.044"/></geometry></visual>
  </link>
  <joint name="finger_1_proximal_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger_1_proximal"/>
    <origin xyz="0.03 0.025 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.4" upper="1.3" effort="1.68" velocity="2"/>
  </joint>
  <link name="finger_1_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.014 0.018 0.04"/></geometry></collision>
    <visual><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.014 0.018 0.04"/></geometry></visual>
  </link>
  <joint name="finger_1_distal_joint" type="revolute">
    <parent link="finger_1_proximal"/>
    <child link="finger_1_distal"/>
    <origin xyz="0 0 0.044" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.2" effort="0.8" velocity="2"/>
  </joint>
  <link name="finger_1_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="finger_1_tip_joint" type="fixed">
    <parent link="finger_1_distal"/>
    <child link="finger_1_tip"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
  <link name="finger_2_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.022" rpy="0 0 0"/><geometry><box size="0.016 0.02 0.044"/></geometry></collision>
    <visual><origin xyz="0 0 0.022" rpy="0 0 0"/><geometry><box size="0.016 0.02 0.044"/></geometry></visual>
  </link>
  <joint name="finger_2_proximal_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger_2_proximal"/>
    <origin xyz="0.03 -0.025 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.4" upper="1.3" effort="1.68" velocity="2"/>
  </joint>
  <link name="finger_2_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.014 0.018 0.04"/></geometry></collision>
    <visual><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.014 0.018 0.04"/></geometry></visual>
  </link>
  <joint name="finger_2_distal_joint" type="revolute">
    <parent link="finger_2_proximal"/>
    <child link="finger_2_distal"/>
    <origin xyz="0 0 0.044" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.2" effort="0.8" velocity="2"/>
  </joint>
  <link name="finger_2_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="finger_2_tip_joint" type="fixed">
    <parent link="finger_2_distal"/>
    <child link="finger_2_tip"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
  <link name="finger_3_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.022" rpy="0 0 0"/><geometry><box size="0.016 0.02 0.044"/></geometry></collision>
    <visual><origin xyz="0 0 0.022" rpy="0 0 0"/><geometry><box size="0.016 0.02 0.044"/></geometry></visual>
  </link>
  <joint name="finger_3_proximal_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger_3_proximal"/>
    <origin xyz="-0.03 0 0" rpy="0 0 3.14159"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.4" upper="1.3" effort="1.68" velocity="2"/>
  </joint>
  <link name="finger_3_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.014 0.018 0.04"/></geometry></collision>
    <visual><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><box size="0.014 0.018 0.04"/></geometry></visual>
  </link>
  <joint name="finger_3_distal_joint" type="revolute">
    <parent link="finger_3_proximal"/>
    <child link="finger_3_distal"/>
    <origin xyz="0 0 0.044" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.2" effort="0.8" velocity="2"/>
  </joint>
  <link name="finger_3_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="finger_3_tip_joint" type="fixed">
    <parent link="finger_3_distal"/>
    <child link="finger_3_tip"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
</robot>
