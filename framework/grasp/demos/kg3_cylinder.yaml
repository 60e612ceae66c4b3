schema_version: 1
hand: kg3
object_cloud: kg3_cylinder_cloud.npz
waypoints:
- wrist_pose: [0.0, 0.0, 0.34225, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1_proximal_joint: -0.35, finger_2_proximal_joint: -0.35, finger_3_proximal_joint: -0.35,
    finger_1_distal_joint: 0.0, finger_2_distal_joint: 0.0, finger_3_distal_joint: 0.0}
- wrist_pose: [0.0, 0.0, 0.24225, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1_proximal_joint: -0.35, finger_2_proximal_joint: -0.35, finger_3_proximal_joint: -0.35,
    finger_1_distal_joint: 0.0, finger_2_distal_joint: 0.0, finger_3_distal_joint: 0.0}
- wrist_pose: [0.0, 0.0, 0.24225, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_1_proximal_joint: -0.2092, finger_2_proximal_joint: -0.2092, finger_3_proximal_joint: -0.2988,
    finger_1_distal_joint: 0.0792, finger_2_distal_joint: 0.0792, finger_3_distal_joint: 0.0288}
