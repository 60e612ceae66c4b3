<?xml version="1.0"?>
<!-- written by 'mantra objects import' from tea_box.ply: metres, the source mesh's frame; one convex collision part per element -->
<robot name="tea_box">
  <link name="tea_box">
    <inertial><origin xyz="5.04859707e-18 2.01888214e-18 1.13841228e-18" rpy="0 0 0"/><mass value="0.06"/><inertia ixx="2.15667e-05" ixy="0" ixz="0" iyy="0.000114727" iyz="0" izz="0.000131473"/></inertial>
    <visual><geometry><mesh filename="visual_36794ada39.obj" scale="1 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="collision_00_a354a29bca.obj" scale="1 1 1"/></geometry></collision>
  </link>
</robot>
