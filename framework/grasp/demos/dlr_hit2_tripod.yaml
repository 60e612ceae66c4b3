schema_version: 1
hand: dlr_hit2
object_cloud: dlr_hit2_tripod_cloud.npz
waypoints:
- wrist_pose: [-0.0724, -0.0837, 0.2, 0.4947, 0.8691, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 0.7693,
    middle_proximal_joint: 1.0519, ring_proximal_joint: 0.0, little_proximal_joint: 0.0,
    thumb_proximal_joint: 0.495335, index_middle_joint: 0.0, middle_middle_joint: 0.0,
    ring_middle_joint: 0.0, little_middle_joint: 0.0, thumb_middle_joint: 0.0, index_distal_joint: 0.0,
    middle_distal_joint: 0.0, ring_distal_joint: 0.0, little_distal_joint: 0.0, thumb_distal_joint: 0.0}
- wrist_pose: [-0.0724, -0.0837, 0.1, 0.4947, 0.8691, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 0.7693,
    middle_proximal_joint: 1.0519, ring_proximal_joint: 0.0, little_proximal_joint: 0.0,
    thumb_proximal_joint: 0.495335, index_middle_joint: 0.0, middle_middle_joint: 0.0,
    ring_middle_joint: 0.0, little_middle_joint: 0.0, thumb_middle_joint: 0.0, index_distal_joint: 0.0,
    middle_distal_joint: 0.0, ring_distal_joint: 0.0, little_distal_joint: 0.0, thumb_distal_joint: 0.0}
- wrist_pose: [-0.0724, -0.0837, 0.1, 0.4947, 0.8691, 0.0, 0.0]
  joints: {index_abduction_joint: 0.0, middle_abduction_joint: 0.0, ring_abduction_joint: 0.0,
    little_abduction_joint: 0.0, thumb_abduction_joint: 0.0, index_proximal_joint: 0.977482,
    middle_proximal_joint: 1.186606, ring_proximal_joint: 0.0, little_proximal_joint: 0.0,
    thumb_proximal_joint: 0.6672814, index_middle_joint: 0.4082, middle_middle_joint: 0.4082,
    ring_middle_joint: 0.0, little_middle_joint: 0.0, thumb_middle_joint: 0.2512,
    index_distal_joint: 0.4082, middle_distal_joint: 0.4082, ring_distal_joint: 0.0,
    little_distal_joint: 0.0, thumb_distal_joint: 0.2512}
