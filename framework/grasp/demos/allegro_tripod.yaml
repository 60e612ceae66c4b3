schema_version: 1
hand: allegro
object_cloud: allegro_tripod_cloud.npz
waypoints:
- wrist_pose: [-0.027112192, 0.005607408, 0.245858589, 1.0, 0.0, 0.0, 0.0]
  joints: {joint_0.0: 0.0, joint_4.0: 0.0, joint_8.0: 0.0, joint_12.0: 1.396, joint_1.0: 0.7,
    joint_5.0: 0.7, joint_9.0: 0.0, joint_13.0: -0.1, joint_2.0: 0.7, joint_6.0: 0.7,
    joint_10.0: 0.0, joint_14.0: 0.15, joint_3.0: 0.56, joint_7.0: 0.56, joint_11.0: 0.0,
    joint_15.0: 0.12}
- wrist_pose: [-0.027112192, 0.005607408, 0.145858589, 1.0, 0.0, 0.0, 0.0]
  joints: {joint_0.0: 0.0, joint_4.0: 0.0, joint_8.0: 0.0, joint_12.0: 1.396, joint_1.0: 0.7,
    joint_5.0: 0.7, joint_9.0: 0.0, joint_13.0: -0.1, joint_2.0: 0.7, joint_6.0: 0.7,
    joint_10.0: 0.0, joint_14.0: 0.15, joint_3.0: 0.56, joint_7.0: 0.56, joint_11.0: 0.0,
    joint_15.0: 0.12}
- wrist_pose: [-0.027112192, 0.005607408, 0.145858589, 1.0, 0.0, 0.0, 0.0]
  joints: {joint_0.0: 0.0, joint_4.0: 0.0, joint_8.0: 0.0, joint_12.0: 1.396, joint_1.0: 0.76,
    joint_5.0: 0.76, joint_9.0: 0.0, joint_13.0: -0.1, joint_2.0: 0.76, joint_6.0: 0.76,
    joint_10.0: 0.0, joint_14.0: 0.371, joint_3.0: 0.608, joint_7.0: 0.608, joint_11.0: 0.0,
    joint_15.0: 0.2968}
