schema_version: 1
hand: wsg50
object_cloud: wsg50_box_wide_cloud.npz
waypoints:
- wrist_pose: [0.0, 0.0, 0.3235, 0.707106781, 0.707106781, 0.0, 0.0]
  joints: {left_finger_joint: -0.003, right_finger_joint: -0.003}
- wrist_pose: [0.0, 0.0, 0.2235, 0.707106781, 0.707106781, 0.0, 0.0]
  joints: {left_finger_joint: -0.003, right_finger_joint: -0.003}
- wrist_pose: [0.0, 0.0, 0.2235, 0.707106781, 0.707106781, 0.0, 0.0]
  joints: {left_finger_joint: 0.01735, right_finger_joint: 0.01735}
