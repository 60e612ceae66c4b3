<?xml version="1.0"?>
<!--
Pisa/IIT SoftHand: anthropomorphic, 19 joints driven by one tendon along the first postural
synergy (1 DoA). Each long finger has abduction, proximal (MCP), middle (PIP) and distal
(DIP) joints (16); the thumb has abduction, middle (MCP) and distal (IP) joints (3). The real hand's
joints are rolling-contact elastic joints; they are modelled here as revolute joints.
Dimension sources (approximate): Catalano et al., "Adaptive synergies for the design and
control of the Pisa/IIT SoftHand", IJRR 33(5), 2014 (human-sized hand) and average adult
hand proportions for the phalanx lengths (index 45/25/20 mm, middle 48/29/21, ring 44/27/20,
little 36/20/18, thumb 40/32 mm); palm modelled as an 84 x 24 x 95 mm box.
The thumb is mounted in opposition (as on the SoftHand): its base is at the thenar end of
the palm (x = 27 mm, y = 0), it points radially out and 32 deg out of the palm plane, and
its flexion sweeps its pad in front of the palm towards the fingers.

Frames: root link "base" = wrist frame. Approach axis = +z = the palm normal (the palm faces
+z, the hand approaches an object along +z). The fingers extend along +y from the palm's
distal edge; +x points towards the thumb side. Every flexion joint rotates about its local
-y axis so that positive values curl the finger towards +z (in front of the palm); abduction
joints rotate about the local x axis (the palm normal at the knuckle). The palm frame "palm"
is at the centre of the palm's front surface (the face at z = 0), axes of the wrist frame.
-->
<robot name="softhand">
  <link name="base">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.5"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 -0.02 -0.012" rpy="0 0 0"/><geometry><box size="0.0672 0.04 0.0192"/></geometry></collision>
    <visual><origin xyz="0 -0.02 -0.012" rpy="0 0 0"/><geometry><box size="0.0672 0.04 0.0192"/></geometry></visual>
  </link>
  <link name="palm">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 -0.012" rpy="0 0 0"/><geometry><box size="0.084 0.095 0.024"/></geometry></collision>
    <visual><origin xyz="0 0 -0.012" rpy="0 0 0"/><geometry><box size="0.084 0.095 0.024"/></geometry></visual>
  </link>
  <joint name="palm_joint" type="fixed">
    <parent link="base"/>
    <child link="palm"/>
    <origin xyz="0 0.0475 0" rpy="0 0 0"/>
  </joint>
  <link name="index_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></visual>
  </link>
  <joint name="index_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="index_knuckle"/>
    <origin xyz="0.029 0.0475 -0.012" rpy="0 1.5708 1.49097"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.35" effort="1.08" velocity="2"/>
  </joint>
  <link name="index_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.045"/></geometry></collision>
    <visual><origin xyz="0 0 0.0225" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.045"/></geometry></visual>
  </link>
  <joint name="index_proximal_joint" type="revolute">
    <parent link="index_knuckle"/>
    <child link="index_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.08" velocity="2"/>
  </joint>
  <link name="index_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.025"/></geometry></collision>
    <visual><origin xyz="0 0 0.0125" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.025"/></geometry></visual>
  </link>
  <joint name="index_middle_joint" type="revolute">
    <parent link="index_proximal"/>
    <child link="index_middle"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.75" effort="0.54" velocity="2"/>
  </joint>
  <link name="index_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0064" rpy="0 0 0"/><geometry><cylinder radius="0.0072" length="0.0128"/></geometry></collision>
    <visual><origin xyz="0 0 0.0064" rpy="0 0 0"/><geometry><cylinder radius="0.0072" length="0.0128"/></geometry></visual>
    <collision><origin xyz="0 0 0.0128" rpy="0 0 0"/><geometry><sphere radius="0.0072"/></geometry></collision>
    <visual><origin xyz="0 0 0.0128" rpy="0 0 0"/><geometry><sphere radius="0.0072"/></geometry></visual>
  </link>
  <joint name="index_distal_joint" type="revolute">
    <parent link="index_middle"/>
    <child link="index_distal"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.4" effort="0.24" velocity="2"/>
  </joint>
  <link name="index_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="index_tip_joint" type="fixed">
    <parent link="index_distal"/>
    <child link="index_tip"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="middle_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></visual>
  </link>
  <joint name="middle_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="middle_knuckle"/>
    <origin xyz="0.009 0.0495 -0.012" rpy="0 1.5708 1.5708"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.35" effort="1.176" velocity="2"/>
  </joint>
  <link name="middle_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.048"/></geometry></collision>
    <visual><origin xyz="0 0 0.024" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.048"/></geometry></visual>
  </link>
  <joint name="middle_proximal_joint" type="revolute">
    <parent link="middle_knuckle"/>
    <child link="middle_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.176" velocity="2"/>
  </joint>
  <link name="middle_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0145" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.029"/></geometry></collision>
    <visual><origin xyz="0 0 0.0145" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.029"/></geometry></visual>
  </link>
  <joint name="middle_middle_joint" type="revolute">
    <parent link="middle_proximal"/>
    <child link="middle_middle"/>
    <origin xyz="0 0 0.048" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.75" effort="0.6" velocity="2"/>
  </joint>
  <link name="middle_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0069" rpy="0 0 0"/><geometry><cylinder radius="0.0072" length="0.013800000000000002"/></geometry></collision>
    <visual><origin xyz="0 0 0.0069" rpy="0 0 0"/><geometry><cylinder radius="0.0072" length="0.013800000000000002"/></geometry></visual>
    <collision><origin xyz="0 0 0.0138" rpy="0 0 0"/><geometry><sphere radius="0.0072"/></geometry></collision>
    <visual><origin xyz="0 0 0.0138" rpy="0 0 0"/><geometry><sphere radius="0.0072"/></geometry></visual>
  </link>
  <joint name="middle_distal_joint" type="revolute">
    <parent link="middle_middle"/>
    <child link="middle_distal"/>
    <origin xyz="0 0 0.029" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.4" effort="0.252" velocity="2"/>
  </joint>
  <link name="middle_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="middle_tip_joint" type="fixed">
    <parent link="middle_distal"/>
    <child link="middle_tip"/>
    <origin xyz="0 0 0.021" rpy="0 0 0"/>
  </joint>
  <link name="ring_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></visual>
  </link>
  <joint name="ring_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="ring_knuckle"/>
    <origin xyz="-0.011 0.0465 -0.012" rpy="0 1.5708 1.65063"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.35" effort="1.092" velocity="2"/>
  </joint>
  <link name="ring_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.022" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.044"/></geometry></collision>
    <visual><origin xyz="0 0 0.022" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.044"/></geometry></visual>
  </link>
  <joint name="ring_proximal_joint" type="revolute">
    <parent link="ring_knuckle"/>
    <child link="ring_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="1.092" velocity="2"/>
  </joint>
  <link name="ring_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0135" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.027"/></geometry></collision>
    <visual><origin xyz="0 0 0.0135" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.027"/></geometry></visual>
  </link>
  <joint name="ring_middle_joint" type="revolute">
    <parent link="ring_proximal"/>
    <child link="ring_middle"/>
    <origin xyz="0 0 0.044" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.75" effort="0.564" velocity="2"/>
  </joint>
  <link name="ring_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0064" rpy="0 0 0"/><geometry><cylinder radius="0.0072" length="0.0128"/></geometry></collision>
    <visual><origin xyz="0 0 0.0064" rpy="0 0 0"/><geometry><cylinder radius="0.0072" length="0.0128"/></geometry></visual>
    <collision><origin xyz="0 0 0.0128" rpy="0 0 0"/><geometry><sphere radius="0.0072"/></geometry></collision>
    <visual><origin xyz="0 0 0.0128" rpy="0 0 0"/><geometry><sphere radius="0.0072"/></geometry></visual>
  </link>
  <joint name="ring_distal_joint" type="revolute">
    <parent link="ring_middle"/>
    <child link="ring_distal"/>
    <origin xyz="0 0 0.027" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.4" effort="0.24" velocity="2"/>
  </joint>
  <link name="ring_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="ring_tip_joint" type="fixed">
    <parent link="ring_distal"/>
    <child link="ring_tip"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
  </joint>
  <link name="little_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></visual>
  </link>
  <joint name="little_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="little_knuckle"/>
    <origin xyz="-0.031 0.0405 -0.012" rpy="0 1.5708 1.72945"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.35" upper="0.35" effort="0.888" velocity="2"/>
  </joint>
  <link name="little_proximal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.036"/></geometry></collision>
    <visual><origin xyz="0 0 0.018" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.036"/></geometry></visual>
  </link>
  <joint name="little_proximal_joint" type="revolute">
    <parent link="little_knuckle"/>
    <child link="little_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.6" effort="0.888" velocity="2"/>
  </joint>
  <link name="little_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.02"/></geometry></collision>
    <visual><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.02"/></geometry></visual>
  </link>
  <joint name="little_middle_joint" type="revolute">
    <parent link="little_proximal"/>
    <child link="little_middle"/>
    <origin xyz="0 0 0.036" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.75" effort="0.456" velocity="2"/>
  </joint>
  <link name="little_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.0054" rpy="0 0 0"/><geometry><cylinder radius="0.0072" length="0.010799999999999999"/></geometry></collision>
    <visual><origin xyz="0 0 0.0054" rpy="0 0 0"/><geometry><cylinder radius="0.0072" length="0.010799999999999999"/></geometry></visual>
    <collision><origin xyz="0 0 0.0108" rpy="0 0 0"/><geometry><sphere radius="0.0072"/></geometry></collision>
    <visual><origin xyz="0 0 0.0108" rpy="0 0 0"/><geometry><sphere radius="0.0072"/></geometry></visual>
  </link>
  <joint name="little_distal_joint" type="revolute">
    <parent link="little_middle"/>
    <child link="little_distal"/>
    <origin xyz="0 0 0.02" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.4" effort="0.216" velocity="2"/>
  </joint>
  <link name="little_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="little_tip_joint" type="fixed">
    <parent link="little_distal"/>
    <child link="little_tip"/>
    <origin xyz="0 0 0.018" rpy="0 0 0"/>
  </joint>
  <link name="thumb_knuckle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></collision>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.00945"/></geometry></visual>
  </link>
  <joint name="thumb_abduction_joint" type="revolute">
    <parent link="palm"/>
    <child link="thumb_knuckle"/>
    <origin xyz="0.027 -0.0475 -0.012" rpy="-0.861268 0.61601 -1.02743"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="1.2" effort="0.864" velocity="2"/>
  </joint>
  <link name="thumb_middle">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.04"/></geometry></collision>
    <visual><origin xyz="0 0 0.02" rpy="0 0 0"/><geometry><cylinder radius="0.009" length="0.04"/></geometry></visual>
  </link>
  <joint name="thumb_middle_joint" type="revolute">
    <parent link="thumb_knuckle"/>
    <child link="thumb_middle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.3" effort="0.864" velocity="2"/>
  </joint>
  <link name="thumb_distal">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0 0.01195" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.0239"/></geometry></collision>
    <visual><origin xyz="0 0 0.01195" rpy="0 0 0"/><geometry><cylinder radius="0.0081" length="0.0239"/></geometry></visual>
    <collision><origin xyz="0 0 0.0239" rpy="0 0 0"/><geometry><sphere radius="0.0081"/></geometry></collision>
    <visual><origin xyz="0 0 0.0239" rpy="0 0 0"/><geometry><sphere radius="0.0081"/></geometry></visual>
  </link>
  <joint name="thumb_distal_joint" type="revolute">
    <parent link="thumb_middle"/>
    <child link="thumb_distal"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.4" effort="0.384" velocity="2"/>
  </joint>
  <link name="thumb_tip">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.02"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="thumb_tip_joint" type="fixed">
    <parent link="thumb_distal"/>
    <child link="thumb_tip"/>
    <origin xyz="0 0 0.032" rpy="0 0 0"/>
  </joint>
</robot>
