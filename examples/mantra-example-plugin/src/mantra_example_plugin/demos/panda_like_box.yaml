schema_version: 1
hand: panda_like
object_cloud: panda_like_box_cloud.npz
waypoints:
- wrist_pose: [-3.059e-06, -1.069e-06, 0.282390827, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: 0.04, right_finger_joint: 0.04}
- wrist_pose: [-3.059e-06, -1.069e-06, 0.182390827, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: 0.04, right_finger_joint: 0.04}
- wrist_pose: [-3.059e-06, -1.069e-06, 0.182390827, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: 0.0296, right_finger_joint: 0.0296}
