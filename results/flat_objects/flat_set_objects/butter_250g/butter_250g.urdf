<?xml version="1.0"?>
<!-- written by 'mantra objects import' from butter_250g.obj: metres, the source mesh's frame; one convex collision part per element -->
<robot name="butter_250g">
  <link name="butter_250g">
    <inertial><origin xyz="-1.24252589e-17 2.21714692e-18 -1.54498574e-18" rpy="0 0 0"/><mass value="0.25"/><inertia ixx="0.000122344" ixy="0" ixz="0" iyy="0.000371317" iyz="0" izz="0.00045141"/></inertial>
    <visual><geometry><mesh filename="visual_169df3baf8.obj" scale="1 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="collision_00_6784bc4921.obj" scale="1 1 1"/></geometry></collision>
  </link>
</robot>
