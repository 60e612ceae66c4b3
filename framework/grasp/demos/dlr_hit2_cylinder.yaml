schema_version: 1
hand: dlr_hit2
object_cloud: dlr_hit2_cylinder_cloud.npz
waypoints:
- wrist_pose: [-0.135, 0.075, 0.09, 0.707106781, 0.0, 0.707106781, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 1.1618,
    middle_proximal_joint: 1.1618, ring_proximal_joint: 1.1461, little_proximal_joint: 0.785,
    thumb_proximal_joint: 0.2355, index_middle_joint: 0.2983, middle_middle_joint: 0.2826,
    ring_middle_joint: 0.3454, little_middle_joint: 0.5652, thumb_middle_joint: 0.0,
    index_distal_joint: 0.2983, middle_distal_joint: 0.2826, ring_distal_joint: 0.3454,
    little_distal_joint: 0.5652, thumb_distal_joint: 0.0}
- wrist_pose: [-0.035, 0.075, 0.09, 0.707106781, 0.0, 0.707106781, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 1.1618,
    middle_proximal_joint: 1.1618, ring_proximal_joint: 1.1461, little_proximal_joint: 0.785,
    thumb_proximal_joint: 0.2355, index_middle_joint: 0.2983, middle_middle_joint: 0.2826,
    ring_middle_joint: 0.3454, little_middle_joint: 0.5652, thumb_middle_joint: 0.0,
    index_distal_joint: 0.2983, middle_distal_joint: 0.2826, ring_distal_joint: 0.3454,
    little_distal_joint: 0.5652, thumb_distal_joint: 0.0}
- wrist_pose: [-0.035, 0.075, 0.09, 0.707106781, 0.0, 0.707106781, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 1.480196,
    middle_proximal_joint: 1.480196, ring_proximal_joint: 1.472503, little_proximal_joint: 1.099,
    thumb_proximal_joint: 0.2355, index_middle_joint: 0.590791, middle_middle_joint: 0.591576,
    ring_middle_joint: 0.614812, little_middle_joint: 0.876688, thumb_middle_joint: 0.0,
    index_distal_joint: 0.590791, middle_distal_joint: 0.591576, ring_distal_joint: 0.614812,
    little_distal_joint: 0.876688, thumb_distal_joint: 0.0}
