<?xml version="1.0"?>
<!--
DLR/HIT Hand II: five identical fingers, 4 joints each (abduction, proximal, middle, distal),
3 DoA per finger: the distal joint is coupled 1:1 to the middle joint (URDF mimic; the FK
treats it as an independent joint, the synergy map couples it). 20 joints, 15 DoA.
Dimension sources (approximate): Liu et al., "Multisensory five-finger dexterous hand: the
DLR/HIT Hand II", IROS 2008 and the DLR/HIT Hand II product sheet: hand about 1.5 x human
size, identical modular fingers with phalanges of ~55 / 30 / 25 mm, abduction +-15 deg,
flexion 0..90 deg, the thumb module mounted on the palm side in opposition. Palm
modelled as a 96 x 26 x 110 mm box. Values are rounded; not verified against CAD.
The thumb is mounted in opposition: its base is at the thenar end of the palm (x = 45 mm,
y = 20 mm), it points radially out and 50 deg out of the palm plane, and its flexion
sweeps its pad in front of the palm towards the index and middle fingertips.

Frames: root link "base" = wrist frame. Approach axis = +z = the palm normal (the palm faces
+z, the hand approaches an object along +z). The fingers extend along +y from the palm's
distal edge; +x points towards the thumb side. Every flexion joint rotates about its local
-y axis so that positive values curl the finger towards +z (in front of the palm); abduction
joints rotate about the local x axis (the palm normal at the knuckle). The palm frame "palm"
is at the centre of the palm's front surface (the face at z = 0), axes of the wrist frame.
-->
<robot name="dlr_hit2">
  <link name="base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 -0.02 -0.013" rpy="0 0 0"/><geometry><box size="0.0768 0.04 0.0208"/></geometry></collision>
    <visual><origin xyz="0 -0.02 -0.013" rpy="0 0 0"/><geometry><box size="0.0768 0.04 0.0208"/></geometry></visual>
  </link>
  <link name="palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 -0.013" rpy="0 0 0"/><geometry><box size="0.096 0.11 0.026"/></geometry></collision>
    <visual><origin xyz="0 0 -0.013" rpy="0 0 0"/><geometry><box size="0.096 0.11 0.026"/></geometry></visual>
  </link>
  <joint name="palm_joint" type="fixed">
    <parent link="base"/>
    <child link="palm"/>
    <origin xyz="0 0.055 0" rpy="0 0 0"/>
  </joint>
  <link name="index_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></visual>
  </link>
  <joint name="index_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="index_knuckle"/>
    <origin xyz="0.034 0.055 -0.013" rpy="0 1.5708 1.5708"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.26" upper="0.26" effort="1.1" velocity="2"/>
  </joint>
  <link name="index_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></collision>
    <visual><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></visual>
  </link>
  <joint name="index_proximal_joint" type="revolute">
    <parent link="index_knuckle"/>
    <child link="index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="1.1" velocity="2"/>
  </joint>
  <link name="index_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></collision>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></visual>
  </link>
  <joint name="index_middle_joint" type="revolute">
    <parent link="index_proximal"/>
    <child link="index_middle"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.55" velocity="2"/>
  </joint>
  <link name="index_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></collision>
    <visual><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></visual>
    <collision><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></visual>
  </link>
  <joint name="index_distal_joint" type="revolute">
    <parent link="index_middle"/>
    <child link="index_distal"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.25" velocity="2"/>
    <mimic joint="index_middle_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="index_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="index_tip_joint" type="fixed">
    <parent link="index_distal"/>
    <child link="index_tip"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="middle_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></visual>
  </link>
  <joint name="middle_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="middle_knuckle"/>
    <origin xyz="0 0.055 -0.013" rpy="0 1.5708 1.5708"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.26" upper="0.26" effort="1.1" velocity="2"/>
  </joint>
  <link name="middle_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></collision>
    <visual><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></visual>
  </link>
  <joint name="middle_proximal_joint" type="revolute">
    <parent link="middle_knuckle"/>
    <child link="middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="1.1" velocity="2"/>
  </joint>
  <link name="middle_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></collision>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></visual>
  </link>
  <joint name="middle_middle_joint" type="revolute">
    <parent link="middle_proximal"/>
    <child link="middle_middle"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.55" velocity="2"/>
  </joint>
  <link name="middle_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></collision>
    <visual><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></visual>
    <collision><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></visual>
  </link>
  <joint name="middle_distal_joint" type="revolute">
    <parent link="middle_middle"/>
    <child link="middle_distal"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.25" velocity="2"/>
    <mimic joint="middle_middle_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="middle_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="middle_tip_joint" type="fixed">
    <parent link="middle_distal"/>
    <child link="middle_tip"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="ring_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></visual>
  </link>
  <joint name="ring_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="ring_knuckle"/>
    <origin xyz="-0.034 0.055 -0.013" rpy="0 1.5708 1.5708"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.26" upper="0.26" effort="1.1" velocity="2"/>
  </joint>
  <link name="ring_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></collision>
    <visual><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></visual>
  </link>
  <joint name="ring_proximal_joint" type="revolute">
    <parent link="ring_knuckle"/>
    <child link="ring_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="1.1" velocity="2"/>
  </joint>
  <link name="ring_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></collision>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></visual>
  </link>
  <joint name="ring_middle_joint" type="revolute">
    <parent link="ring_proximal"/>
    <child link="ring_middle"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.55" velocity="2"/>
  </joint>
  <link name="ring_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></collision>
    <visual><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></visual>
    <collision><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></visual>
  </link>
  <joint name="ring_distal_joint" type="revolute">
    <parent link="ring_middle"/>
    <child link="ring_distal"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.25" velocity="2"/>
    <mimic joint="ring_middle_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="ring_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="ring_tip_joint" type="fixed">
    <parent link="ring_distal"/>
    <child link="ring_tip"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="little_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></visual>
  </link>
  <joint name="little_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="little_knuckle"/>
    <origin xyz="-0.06 0.04 -0.013" rpy="0 1.5708 1.76819"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.26" upper="0.26" effort="1.1" velocity="2"/>
  </joint>
  <link name="little_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></collision>
    <visual><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></visual>
  </link>
  <joint name="little_proximal_joint" type="revolute">
    <parent link="little_knuckle"/>
    <child link="little_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="1.1" velocity="2"/>
  </joint>
  <link name="little_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></collision>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></visual>
  </link>
  <joint name="little_middle_joint" type="revolute">
    <parent link="little_proximal"/>
    <child link="little_middle"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.55" velocity="2"/>
  </joint>
  <link name="little_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></collision>
    <visual><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></visual>
    <collision><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></visual>
  </link>
  <joint name="little_distal_joint" type="revolute">
    <parent link="little_middle"/>
    <child link="little_distal"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.25" velocity="2"/>
    <mimic joint="little_middle_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="little_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="little_tip_joint" type="fixed">
    <parent link="little_distal"/>
    <child link="little_tip"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="thumb_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.0105"/></geometry></visual>
  </link>
  <joint name="thumb_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="thumb_knuckle"/>
    <origin xyz="0.045 -0.035 -0.013" rpy="-0.595702 0.381577 -1.06844"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.26" upper="0.26" effort="1.1" velocity="2"/>
  </joint>
  <link name="thumb_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></collision>
    <visual><origin xyz="0 0 0.0275" rpy="0 0 0"/><geometry><cylinder radius="0.01" length="0.055"/></geometry></visual>
  </link>
  <joint name="thumb_proximal_joint" type="revolute">
    <parent link="thumb_knuckle"/>
    <child link="thumb_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="1.1" velocity="2"/>
  </joint>
  <link name="thumb_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></collision>
    <visual><origin xyz="0 0 0.015" rpy="0 0 0"/><geometry><cylinder radius="0.009000000000000001" length="0.03"/></geometry></visual>
  </link>
  <joint name="thumb_middle_joint" type="revolute">
    <parent link="thumb_proximal"/>
    <child link="thumb_middle"/>
    <origin xyz="0 0 0.055" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.55" velocity="2"/>
  </joint>
  <link name="thumb_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></collision>
    <visual><origin xyz="0 0 0.0085" rpy="0 0 0"/><geometry><cylinder radius="0.008" length="0.017"/></geometry></visual>
    <collision><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></collision>
    <visual><origin xyz="0 0 0.017" rpy="0 0 0"/><geometry><sphere radius="0.008"/></geometry></visual>
  </link>
  <joint name="thumb_distal_joint" type="revolute">
    <parent link="thumb_middle"/>
    <child link="thumb_distal"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.57" effort="0.25" velocity="2"/>
    <mimic joint="thumb_middle_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="thumb_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="thumb_tip_joint" type="fixed">
    <parent link="thumb_distal"/>
    <child link="thumb_tip"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
</robot>
