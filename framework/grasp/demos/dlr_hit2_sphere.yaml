schema_version: 1
hand: dlr_hit2
object_cloud: dlr_hit2_sphere_cloud.npz
waypoints:
- wrist_pose: [0.0, 0.09, 0.185383149, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 0.0,
    middle_proximal_joint: 0.0, ring_proximal_joint: 0.0, little_proximal_joint: 0.0,
    thumb_proximal_joint: 0.2355, index_middle_joint: 0.0, middle_middle_joint: 0.0,
    ring_middle_joint: 0.0, little_middle_joint: 0.0, thumb_middle_joint: 0.0, index_distal_joint: 0.0,
    middle_distal_joint: 0.0, ring_distal_joint: 0.0, little_distal_joint: 0.0, thumb_distal_joint: 0.0}
- wrist_pose: [0.0, 0.09, 0.085383149, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 0.0,
    middle_proximal_joint: 0.0, ring_proximal_joint: 0.0, little_proximal_joint: 0.0,
    thumb_proximal_joint: 0.2355, index_middle_joint: 0.0, middle_middle_joint: 0.0,
    ring_middle_joint: 0.0, little_middle_joint: 0.0, thumb_middle_joint: 0.0, index_distal_joint: 0.0,
    middle_distal_joint: 0.0, ring_distal_joint: 0.0, little_distal_joint: 0.0, thumb_distal_joint: 0.0}
- wrist_pose: [0.0, 0.09, 0.085383149, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 1.2717,
    middle_proximal_joint: 0.9577, ring_proximal_joint: 1.2717, little_proximal_joint: 1.57,
    thumb_proximal_joint: 1.22303, index_middle_joint: 0.4867, middle_middle_joint: 0.6751,
    ring_middle_joint: 0.4867, little_middle_joint: 1.57, thumb_middle_joint: 0.0157,
    index_distal_joint: 0.4867, middle_distal_joint: 0.6751, ring_distal_joint: 0.4867,
    little_distal_joint: 1.57, thumb_distal_joint: 0.0157}
