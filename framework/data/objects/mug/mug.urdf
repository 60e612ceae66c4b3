<?xml version="1.0"?>
<!-- The built-in mug: pybullet_data's objects/mug.obj (bullet3, zlib licence) as its
     visual mesh, unchanged, and as its collision geometry a CoACD decomposition of that
     mesh (mug_coacd.obj, 32 convex parts; scripts/generate_object_manifest.py writes it).
     pybullet_data's own mug_col.obj is a solid cylinder with a handle: it fills the cup
     that the visual mesh, and so every simulated camera, shows open. See README.md. -->
<robot name="mug">
  <link name="base_link">
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.2333"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0003"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="mug.obj"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry>
        <mesh filename="mug_coacd.obj"/>
      </geometry>
    </collision>
  </link>
</robot>
