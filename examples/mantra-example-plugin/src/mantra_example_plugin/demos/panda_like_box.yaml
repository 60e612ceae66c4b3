schema_version: 1
hand: panda_like
object_cloud: panda_like_box_cloud.npz
waypoints:
- wrist_pose: [-1.239e-06, 1.2956e-05, 0.232390909, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: 0.04, right_finger_joint: 0.04}
- wrist_pose: [-1.239e-06, 1.2956e-05, 0.132390909, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: 0.04, right_finger_joint: 0.04}
- wrist_pose: [-1.239e-06, 1.2956e-05, 0.132390909, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: 0.0248, right_finger_joint: 0.0248}
