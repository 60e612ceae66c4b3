schema_version: 1
hand: dlr_hit2
object_cloud: dlr_hit2_sphere_cloud.npz
waypoints:
- wrist_pose: [0.0, 0.09, 0.184783275, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, index_proximal_joint: 0.0, index_middle_joint: 0.0,
    index_distal_joint: 0.0, middle_abduction_joint: 0.0, middle_proximal_joint: 0.0,
    middle_middle_joint: 0.0, middle_distal_joint: 0.0, ring_abduction_joint: 0.0,
    ring_proximal_joint: 0.0, ring_middle_joint: 0.0, ring_distal_joint: 0.0, little_abduction_joint: 0.0,
    little_proximal_joint: 0.0, little_middle_joint: 0.0, little_distal_joint: 0.0,
    thumb_abduction_joint: 0.0, thumb_proximal_joint: 0.2355, thumb_middle_joint: 0.0,
    thumb_distal_joint: 0.0}
- wrist_pose: [0.0, 0.09, 0.084783275, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, index_proximal_joint: 0.0, index_middle_joint: 0.0,
    index_distal_joint: 0.0, middle_abduction_joint: 0.0, middle_proximal_joint: 0.0,
    middle_middle_joint: 0.0, middle_distal_joint: 0.0, ring_abduction_joint: 0.0,
    ring_proximal_joint: 0.0, ring_middle_joint: 0.0, ring_distal_joint: 0.0, little_abduction_joint: 0.0,
    little_proximal_joint: 0.0, little_middle_joint: 0.0, little_distal_joint: 0.0,
    thumb_abduction_joint: 0.0, thumb_proximal_joint: 0.2355, thumb_middle_joint: 0.0,
    thumb_distal_joint: 0.0}
- wrist_pose: [0.0, 0.09, 0.084783275, 1.0, 0.0, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, index_proximal_joint: 1.2874, index_middle_joint: 0.3925,
    index_distal_joint: 0.3925, middle_abduction_joint: 0.0, middle_proximal_joint: 0.9577,
    middle_middle_joint: 0.6908, middle_distal_joint: 0.6908, ring_abduction_joint: 0.0,
    ring_proximal_joint: 1.2874, ring_middle_joint: 0.4082, ring_distal_joint: 0.4082,
    little_abduction_joint: 0.0, little_proximal_joint: 1.57, little_middle_joint: 1.57,
    little_distal_joint: 1.57, thumb_abduction_joint: 0.0, thumb_proximal_joint: 1.236375,
    thumb_middle_joint: 0.0, thumb_distal_joint: 0.0}
