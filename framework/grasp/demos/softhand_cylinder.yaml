schema_version: 1
hand: softhand
object_cloud: softhand_cylinder_cloud.npz
waypoints:
- wrist_pose: [-0.128, 0.065, 0.075, 0.707106781, 0.0, 0.707106781, 0.0]
  joints: {index_abduction_joint: 0.078, middle_abduction_joint: 0.0, ring_abduction_joint: -0.052,
    little_abduction_joint: -0.104, thumb_abduction_joint: 0.432, index_proximal_joint: 0.624,
    middle_proximal_joint: 0.624, ring_proximal_joint: 0.624, little_proximal_joint: 0.624,
    thumb_middle_joint: 0.384, index_middle_joint: 0.72, middle_middle_joint: 0.72,
    ring_middle_joint: 0.72, little_middle_joint: 0.72, thumb_distal_joint: 0.432,
    index_distal_joint: 0.528, middle_distal_joint: 0.528, ring_distal_joint: 0.528,
    little_distal_joint: 0.528}
- wrist_pose: [-0.028, 0.065, 0.075, 0.707106781, 0.0, 0.707106781, 0.0]
  joints: {index_abduction_joint: 0.078, middle_abduction_joint: 0.0, ring_abduction_joint: -0.052,
    little_abduction_joint: -0.104, thumb_abduction_joint: 0.432, index_proximal_joint: 0.624,
    middle_proximal_joint: 0.624, ring_proximal_joint: 0.624, little_proximal_joint: 0.624,
    thumb_middle_joint: 0.384, index_middle_joint: 0.72, middle_middle_joint: 0.72,
    ring_middle_joint: 0.72, little_middle_joint: 0.72, thumb_distal_joint: 0.432,
    index_distal_joint: 0.528, middle_distal_joint: 0.528, ring_distal_joint: 0.528,
    little_distal_joint: 0.528}
- wrist_pose: [-0.028, 0.065, 0.075, 0.707106781, 0.0, 0.707106781, 0.0]
  joints: {index_abduction_joint: 0.03042, middle_abduction_joint: 0.0, ring_abduction_joint: -0.02236,
    little_abduction_joint: -0.06344, thumb_abduction_joint: 0.9, index_proximal_joint: 1.03636,
    middle_proximal_joint: 1.0634, ring_proximal_joint: 1.00932, little_proximal_joint: 0.88764,
    thumb_middle_joint: 0.8, index_middle_joint: 1.1958, middle_middle_joint: 1.227,
    ring_middle_joint: 1.1646, little_middle_joint: 1.0242, thumb_distal_joint: 0.9,
    index_distal_joint: 0.87692, middle_distal_joint: 0.8998, ring_distal_joint: 0.85404,
    little_distal_joint: 0.75108}
