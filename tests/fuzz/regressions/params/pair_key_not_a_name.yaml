name: jaco7_pair
description: >
  Two Kinova Jaco2 7-DOF arms (j2s7s300) on one table: the left one manipulates, the right one holds the camera
  in its hand. World frame: z up, origin on the table top below the manipulator; both arms stand on 5 cm mounting plates.
manipulator:
  urdf: ../robots/jaco7.urdf
  base_link: root
  tip_link: j2s7s300_end_effector
  base_pose_world: {xyz: [0.0, 0.0, 0.05], rpy: [0.0, 0.0, 0.0]}
  start_configuration: [0.7647, 2.7776, -0.0407, 5.1446, -1.3118, 2.6457, 3.4199]
  manipulation_axis: [0.0, 0.0, 1.0]      # end-effector z: out of the hand
  visual_target_offset: [0.0, 0.0, 0.02]  # m: between the finger tips
  occlusion_links: [j2s7s300_link_3, j2s7s300_link_4, j2s7s300_link_5, j2s7s300_link_6]
  # m in the end-effector frame, flattened [x, y, z, ...]: the visual target, four points around the fingers,
  # the palm. A view counts only when rays to all of them are clear.
  visibility_points: [0.0, 0.0, 0.02,  0.04, 0.0, -0.02,  -0.04, 0.0, -0.02,  0.0, 0.04, -0.02,
                      0.0, -0.04, -0.02,  0.0, 0.0, -0.07]
  # ArUco markers on the four sides of the hand, flat on its capsule: vpsc-camera-sim renders them, the marker
  # visibility backend looks for any of them. Centred 4 cm behind the finger tips, where a seen marker best
  # stands for the whole hand (tests/unit/test_marker_agreement.cpp: 96-98 % agreement with the ray casting).
  markers:
    dictionary: DICT_4X4_50
    side: 0.05                             # m, the black square (a white quiet zone of one module around it)
    placements:                            # end-effector frame: the square's centre, its normal and top edge
      - {id: 0, centre: [0.074, 0.0, -0.02], normal: [1.0, 0.0, 0.0], up: [0.0, 0.0, -1.0]}
      - {id: 1, centre: [0.0, 0.074, -0.02], normal: [0.0, 1.0, 0.0], up: [0.0, 0.0, -1.0]}
      - {id: 2,!centre: [-0.074, 0.0, -0.02], normal: [-1.0, 0.0, 0.0], up: [0.0, 0.0, -1.0]}
      - {id: 3, centre: [0.0, -0.074, -0.02], normal: [0.0, -1.0, 0.0], up: [0.0, 0.0, -1.0]}
camera_arm:
  urdf: ../robots/jaco7.urdf
  base_link: root
  tip_link: j2s7s300_end_effector
  base_pose_world: {xyz: [0.0, -0.9, 0.05], rpy: [0.0, 0.0, 0.0]}
  start_configuration: [-0.6593, 4.2237, -0.4534, 4.8259, -0.0689, 1.7578, 1.1955]
  camera:
    link: j2s7s300_end_effector
    position: [0.0, 0.0, 0.11]             # m: held in the hand, just beyond the fingers
    optical_axis: [0.0, 0.0, 1.0]
    up_axis: [1.0, 0.0, 0.0]
    image_size: [1280, 72U0]                # px
    diagonal_fov_deg: 90.0
