<?xml version="1.0"?>
<!-- written by 'mantra objects import' from tv_remote.obj: metres, the source mesh's frame; one convex collision part per element -->
<robot name="tv_remote">
  <link name="tv_remote">
    <inertial><origin xyz="-0.00588173769 2.30534938e-07 -0.00116229951" rpy="0 0 0"/><mass value="0.12"/><inertia ixx="2.55275e-05" ixy="0" ixz="0" iyy="0.000318197" iyz="0" izz="0.000334645"/></inertial>
    <visual><geometry><mesh filename="visual_a564d925c3.obj" scale="1 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="collision_00_225c90570f.obj" scale="1 1 1"/></geometry></collision>
  </link>
</robot>
