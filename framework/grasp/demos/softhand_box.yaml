schema_version: 1
hand: softhand
object_cloud: softhand_box_cloud.npz
waypoints:
- wrist_pose: [-0.01, 0.06, 0.22, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.066, middle_abduction_joint: 0.0, ring_abduction_joint: -0.044,
    little_abduction_joint: -0.088, thumb_abduction_joint: 0.504, index_proximal_joint: 0.728,
    middle_proximal_joint: 0.728, ring_proximal_joint: 0.728, little_proximal_joint: 0.728,
    thumb_middle_joint: 0.448, index_middle_joint: 0.84, middle_middle_joint: 0.84,
    ring_middle_joint: 0.84, little_middle_joint: 0.84, thumb_distal_joint: 0.504,
    index_distal_joint: 0.616, middle_distal_joint: 0.616, ring_distal_joint: 0.616,
    little_distal_joint: 0.616}
- wrist_pose: [-0.01, 0.06, 0.12, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.066, middle_abduction_joint: 0.0, ring_abduction_joint: -0.044,
    little_abduction_joint: -0.088, thumb_abduction_joint: 0.504, index_proximal_joint: 0.728,
    middle_proximal_joint: 0.728, ring_proximal_joint: 0.728, little_proximal_joint: 0.728,
    thumb_middle_joint: 0.448, index_middle_joint: 0.84, middle_middle_joint: 0.84,
    ring_middle_joint: 0.84, little_middle_joint: 0.84, thumb_distal_joint: 0.504,
    index_distal_joint: 0.616, middle_distal_joint: 0.616, ring_distal_joint: 0.616,
    little_distal_joint: 0.616}
- wrist_pose: [-0.01, 0.06, 0.12, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.033, middle_abduction_joint: 0.0, ring_abduction_joint: -0.02376,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.9, index_proximal_joint: 1.014,
    middle_proximal_joint: 1.014, ring_proximal_joint: 0.99112, little_proximal_joint: 1.3,
    thumb_middle_joint: 0.8, index_middle_joint: 1.17, middle_middle_joint: 1.17,
    ring_middle_joint: 1.1436, little_middle_joint: 1.5, thumb_distal_joint: 0.9,
    index_distal_joint: 0.858, middle_distal_joint: 0.858, ring_distal_joint: 0.83864,
    little_distal_joint: 1.1}
