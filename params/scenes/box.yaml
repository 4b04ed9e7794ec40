name: box
description: >
  An open cardboard box, 0.46 m square and 0.24 m tall (1.5 cm walls), stands on the table in front of the
  robots. The manipulator, its tool pointing straight down, reaches into it: the visual target is 12.5 cm above
  the box floor, 11.5 cm below the rim.
notes: >
  The walls hide the tool from every side: a clear view needs a view from above, within about 60 degrees of
  vertical. The manipulator's own wrist is above the tool and blocks the straight-down view.
expected_view_direction: [0.0, 0.0, 1.0]   # unit, from the end effector towards a camera that sees it
# The manipulator's task configuration per robot pair (rad), found with `vpsc-scene-check solve` for the
# tool link at (0.45, -0.35, 0.235) / (0.45, -0.35, 0.16) m, pointing down (UR5 / Jaco).
manipulator_configurations:
  ur5_sawyer: [-0.8523, -1.2302, 1.8299, -2.1703, -1.5705, -2.4231]
  jaco7_pair: [0.7915, 2.2740, -0.2828, 4.4367, 0.2534, 2.1279, 5.1821]
objects:
  - {name: table, type: box, pose: {xyz: [0.45, -0.45, -0.38], rpy: [0, 0, 0]}, size: [1.5, 1.9, 0.76]}  # a solid bench down to the floor
  - {name: box_wall_front, type: box, pose: {xyz: [0.2275, -0.35, 0.12], rpy: [0, 0, 0]}, size: [0.015, 0.46, 0.24]}
  - {name: box_wall_back, type: box, pose: {xyz: [0.6725, -0.35, 0.12], rpy: [0, 0, 0]}, size: [0.015, 0.46, 0.24]}
  - {name: box_wall_left, type: box, pose: {xyz: [0.45, -0.5725, 0.12], rpy: [0, 0, 0]}, size: [0.46, 0.015, 0.24]}
  - {name: box_wall_right, type: box, pose: {xyz: [0.45, -0.1275, 0.12], rpy: [0, 0, 0]}, size: [0.46, 0.015, 0.24]}
