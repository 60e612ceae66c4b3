schema_version: 1
hand: jaco_hand
object_cloud: jaco_hand_box_cloud.npz
waypoints:
- wrist_pose: [0.001883805, 0.00360675, 0.306787881, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1: 0.39, finger_2: 0.39, finger_3: 0.39}
- wrist_pose: [0.001883805, 0.00360675, 0.206787881, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1: 0.39, finger_2: 0.39, finger_3: 0.39}
- wrist_pose: [0.001883805, 0.00360675, 0.206787881, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1: 1.0332, finger_2: 0.9084, finger_3: 0.8892}
