<?xml version="1.0"?>
<!-- written by 'mantra objects import' from butter_scan.ply: metres, the source mesh's frame; one convex collision part per element -->
<robot name="butter_scan">
  <link name="butter_scan">
    <inertial><origin xyz="1.62190955e-10 4.70455646e-15 5.47198901e-05" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="8.00772e-05" ixy="0" ixz="0" iyy="0.000242723" iyz="0" izz="0.00029737"/></inertial>
    <visual><geometry><mesh filename="visual_1146c0753c.obj" scale="1 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="collision_00_6a1c02fefd.obj" scale="1 1 1"/></geometry></collision>
  </link>
</robot>
