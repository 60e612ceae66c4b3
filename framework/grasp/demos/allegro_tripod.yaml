schema_version: 1
hand: allegro
object_cloud: allegro_tripod_cloud.npz
waypoints:
- wrist_pose: [-0.020874266, -0.015575591, 0.242185727, 1.0, 0.0, 0.0, 0.0]
  joints: {joint_0.0: 0.0, joint_4.0: 0.0, joint_8.0: 0.0, joint_12.0: 1.396, joint_1.0: 1.317,
    joint_5.0: 1.317, joint_9.0: 0.0, joint_13.0: 0.357, joint_2.0: 0.082, joint_6.0: 0.082,
    joint_10.0: 0.0, joint_14.0: -0.1, joint_3.0: -0.143, joint_7.0: -0.143, joint_11.0: 0.0,
    joint_15.0: 0.687}
- wrist_pose: [-0.020874266, -0.015575591, 0.142185727, 1.0, 0.0, 0.0, 0.0]
  joints: {joint_0.0: 0.0, joint_4.0: 0.0, joint_8.0: 0.0, joint_12.0: 1.396, joint_1.0: 1.317,
    joint_5.0: 1.317, joint_9.0: 0.0, joint_13.0: 0.357, joint_2.0: 0.082, joint_6.0: 0.082,
    joint_10.0: 0.0, joint_14.0: -0.1, joint_3.0: -0.143, joint_7.0: -0.143, joint_11.0: 0.0,
    joint_15.0: 0.687}
- wrist_pose: [-0.020874266, -0.015575591, 0.142185727, 1.0, 0.0, 0.0, 0.0]
  joints: {joint_0.0: 0.0, joint_4.0: 0.0, joint_8.0: 0.0, joint_12.0: 1.396, joint_1.0: 1.4049,
    joint_5.0: 1.4049, joint_9.0: 0.0, joint_13.0: 0.357, joint_2.0: 0.2239, joint_6.0: 0.2239,
    joint_10.0: 0.0, joint_14.0: -0.04519, joint_3.0: -0.0104, joint_7.0: -0.0104,
    joint_11.0: 0.0, joint_15.0: 0.687}
