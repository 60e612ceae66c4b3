<?xml version="1.0"?>
<!-- written by 'mantra objects import' from glasses_case.obj: metres, the source mesh's frame; one convex collision part per element -->
<robot name="glasses_case">
  <link name="glasses_case">
    <inertial><origin xyz="-1.55177359e-06 6.81097605e-06 0.000733940007" rpy="0 0 0"/><mass value="0.08"/><inertia ixx="2.27178e-05" ixy="0" ixz="0" iyy="0.00013024" iyz="0" izz="0.000143613"/></inertial>
    <visual><geometry><mesh filename="visual_23072f404f.obj" scale="1 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="collision_00_29e03ca43e.obj" scale="1 1 1"/></geometry></collision>
  </link>
</robot>
