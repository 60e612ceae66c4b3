<?xml version="1.0"?>
<!-- written by 'mantra objects import' from tuna_can.obj: metres, the source mesh's frame; one convex collision part per element -->
<robot name="tuna_can">
  <link name="tuna_can">
    <inertial><origin xyz="-6.65048307e-05 4.10197312e-05 -2.63446875e-05" rpy="0 0 0"/><mass value="0.185"/><inertia ixx="0.000105359" ixy="0" ixz="0" iyy="0.000105359" iyz="0" izz="0.000170758"/></inertial>
    <visual><geometry><mesh filename="visual_d4bc663fc6.obj" scale="1 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="collision_00_e22fab821d.obj" scale="1 1 1"/></geometry></collision>
    <collision><geometry><mesh filename="collision_01_67d633c898.obj" scale="1 1 1"/></geometry></collision>
    <collision><geometry><mesh filename="collision_02_9d734c0b5c.obj" scale="1 1 1"/></geometry></collision>
  </link>
</robot>
