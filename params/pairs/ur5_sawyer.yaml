name: ur5_sawyer
description: >
  UR5 manipulator with a parallel gripper and a Sawyer holding the camera, side by side on one table (the
  paper's Fig. 1 setup). World frame: z up, origin on the table top below the UR5 base; both arms stand on 5 cm mounting plates, the Sawyer 1 m to
  the UR5's right.
manipulator:
  urdf: ../robots/ur5.urdf
  base_link: base_link
  tip_link: tool0
  base_pose_world: {xyz: [0.0, 0.0, 0.05], rpy: [0.0, 0.0, 0.0]}
  start_configuration: [-0.6526, -1.3353, 2.0379, -2.9442, -1.1266, 1.0751]
  manipulation_axis: [0.0, 0.0, 1.0]      # tool0 z: out of the flange
  visual_target_offset: [0.0, 0.0, 0.11]  # m in tool0: between the gripper fingers
  extra_capsules:                          # a generic two-finger gripper body on the flange
    - {link: tool0, a: [0.0, 0.0, 0.02], b: [0.0, 0.0, 0.09], radius: 0.045}
  occlusion_links: [upper_arm_link, forearm_link]
  # m in tool0, flattened [x, y, z, ...]: the visual target, four points around the fingers, the gripper root.
  # A view counts only when rays to all of them are clear.
  visibility_points: [0.0, 0.0, 0.11,  0.04, 0.0, 0.08,  -0.04, 0.0, 0.08,  0.0, 0.04, 0.08,  0.0, -0.04, 0.08,
                      0.0, 0.0, 0.03]
  # ArUco markers on the four sides of the gripper body, flat on its capsule (the paper's hardware had markers
  # around the gripper): vpsc-camera-sim renders them, the marker visibility backend looks for any of them.
  # Centred between the gripper root and the fingers, where a seen marker best stands for the whole tool
  # (tests/unit/test_marker_agreement.cpp: 97-100 % agreement with the ray casting in the three scenes).
  markers:
    dictionary: DICT_4X4_50
    side: 0.04                             # m, the black square (a white quiet zone of one module around it)
    placements:                            # tool0 frame: the square's centre, its normal and its top edge
      - {id: 0, centre: [0.046, 0.0, 0.065], normal: [1.0, 0.0, 0.0], up: [0.0, 0.0, -1.0]}
      - {id: 1, centre: [0.0, 0.046, 0.065], normal: [0.0, 1.0, 0.0], up: [0.0, 0.0, -1.0]}
      - {id: 2, centre: [-0.046, 0.0, 0.065], normal: [-1.0, 0.0, 0.0], up: [0.0, 0.0, -1.0]}
      - {id: 3, centre: [0.0, -0.046, 0.065], normal: [0.0, -1.0, 0.0], up: [0.0, 0.0, -1.0]}
camera_arm:
  urdf: ../robots/sawyer.urdf
  base_link: base
  tip_link: right_hand
  base_pose_world: {xyz: [0.0, -1.0, 0.05], rpy: [0.0, 0.0, 0.0]}
  start_configuration: [0.6178, -1.0652, -0.1197, 0.4120, 0.3064, 1.7832, -0.2785]
  extra_capsules:                          # the webcam housing on the tool plate
    - {link: right_hand, a: [0.0, 0.0, 0.01], b: [0.0, 0.0, 0.03], radius: 0.045}
  camera:
    link: right_hand
    position: [0.0, 0.0, 0.08]             # m: optical centre, just ahead of the housing
    optical_axis: [0.0, 0.0, 1.0]
    up_axis: [0.0, -1.0, 0.0]
    image_size: [1280, 720]                # px (Logitech C920-class webcam)
    diagonal_fov_deg: 90.0
