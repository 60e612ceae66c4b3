<?xml version="1.0"?>
<!-- written by 'mantra objects import' from sauce_bottle.stl: metres, the source mesh's frame; one convex collision part per element -->
<robot name="sauce_bottle">
  <link name="sauce_bottle">
    <inertial><origin xyz="-0.0163250763 -1.90258429e-18 9.27430644e-08" rpy="0 0 0"/><mass value="0.2"/><inertia ixx="3.17516e-05" ixy="0" ixz="0" iyy="0.000414209" iyz="0" izz="0.000414209"/></inertial>
    <visual><geometry><mesh filename="visual_822194a761.obj" scale="1 1 1"/></geometry></visual>
    <collision><geometry><mesh filename="collision_00_8e9787535a.obj" scale="1 1 1"/></geometry></collision>
  </link>
</robot>
