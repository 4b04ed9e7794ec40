name: refrigerator
description: >
  A 0.6 m wide compact refrigerator stands on the table in front of the manipulator, its door open flat against
  the wall (not modelled), its opening facing the robots (-x). The manipulator reaches 28 cm deep onto the
  bottom shelf (the compartment floor at z = 0.05 m, the first shelf above it at z = 0.40 m).
notes: >
  The cabinet's walls, top and shelves hide the tool from every viewpoint except one in front of the opening
  at roughly bottom-shelf height: a clear view needs a forward view along the manipulator's approach direction
  (+x). The manipulator's own forearm comes in through the same opening and blocks the straight-behind view.
expected_view_direction: [-1.0, 0.0, 0.0]   # unit, from the end effector towards a camera that sees it
# The manipulator's task configuration per robot pair (rad), found with `vpsc-scene-check solve` for the
# tool link at (0.44, -0.35, 0.20) / (0.53, -0.35, 0.20) m, pointing +x (UR5 / Jaco).
manipulator_configurations:
  ur5_sawyer: [-0.9945, -1.1523, 1.7880, -0.6357, 0.5763, -1.5708]
  jaco7_pair: [1.2184, 1.9598, -0.4708, 4.9348, -2.0773, 2.0472, 4.7516]
# A collision-free camera-arm start for the live graph (vpsc-robot-sim), where the pair file's own start
# collides with this scene (found by seeded random sampling, >= 4 cm from the scene).
camera_arm_configurations:
  ur5_sawyer: [-0.0567, -3.1089, 2.5764, 2.7192, -1.8575, 0.3140, 3.5926]
objects:
  - {name: table, type: box, pose: {xyz: [0.45, -0.45, -0.38], rpy: [0, 0, 0]}, size: [1.5, 1.9, 0.76]}  # a solid bench down to the floor
  - {name: fridge_plinth, type: box, pose: {xyz: [0.625, -0.35, 0.025], rpy: [0, 0, 0]}, size: [0.55, 0.6, 0.05]}
  - {name: fridge_left_wall, type: box, pose: {xyz: [0.625, -0.635, 0.425], rpy: [0, 0, 0]}, size: [0.55, 0.03, 0.85]}
  - {name: fridge_right_wall, type: box, pose: {xyz: [0.625, -0.065, 0.425], rpy: [0, 0, 0]}, size: [0.55, 0.03, 0.85]}
  - {name: fridge_back_wall, type: box, pose: {xyz: [0.885, -0.35, 0.425], rpy: [0, 0, 0]}, size: [0.03, 0.6, 0.85]}
  - {name: fridge_top, type: box, pose: {xyz: [0.625, -0.35, 0.835], rpy: [0, 0, 0]}, size: [0.55, 0.6, 0.03]}
  - {name: fridge_shelf, type: box, pose: {xyz: [0.64, -0.35, 0.41], rpy: [0, 0, 0]}, size: [0.46, 0.54, 0.02]}
  - {name: fridge_upper_shelf, type: box, pose: {xyz: [0.64, -0.35, 0.62], rpy: [0, 0, 0]}, size: [0.46, 0.54, 0.02]}
