schema_version: 1
hand: kg3
object_cloud: kg3_cylinder_cloud.npz
waypoints:
- wrist_pose: [0.0, 0.0, 0.3442, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1_proximal_joint: -0.35, finger_1_distal_joint: 0.0, finger_2_proximal_joint: -0.35,
    finger_2_distal_joint: 0.0, finger_3_proximal_joint: -0.35, finger_3_distal_joint: 0.0}
- wrist_pose: [0.0, 0.0, 0.2442, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1_proximal_joint: -0.35, finger_1_distal_joint: 0.0, finger_2_proximal_joint: -0.35,
    finger_2_distal_joint: 0.0, finger_3_proximal_joint: -0.35, finger_3_distal_joint: 0.0}
- wrist_pose: [0.0, 0.0, 0.2442, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1_proximal_joint: -0.158, finger_1_distal_joint: 0.108, finger_2_proximal_joint: -0.2348,
    finger_2_distal_joint: 0.0648, finger_3_proximal_joint: -0.3372, finger_3_distal_joint: 0.0072}
