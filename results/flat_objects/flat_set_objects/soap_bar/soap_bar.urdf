<?xml version="1.0"?>
<!-- written by 'mantra objects import' from soap_bar.stl: metres, the source mesh's frame; one convex collision part per element -->
<robot name="soap_bar">
  <link name="soap_bar">
    <inertial><origin xyz="2.19382652e-18 -1.21989129e-18 5.19854431e-20" rpy="0 0 0"/><mass value="0.11"/><inertia ixx="3.58348e-05" ixy="0" ixz="0" iyy="7.26174e-05" iyz="0" izz="9.56353e-05"/></inertial>
    <visual><geometry><mesh filename="visual_8d5441e3f3.obj" scale="1 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="collision_00_66211bbbf5.obj" scale="1 1 1"/></geometry></collision>
  </link>
</robot>
