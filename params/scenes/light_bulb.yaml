name: light_bulb
description: >
  A ceiling over the whole work cell (its underside at z = 0.90 m above the table) with a square lamp housing hanging from it, open
  below: 0.24 m across, its rim 0.24 m below the ceiling, a socket in its top. The manipulator, its tool
  pointing straight up, holds a bulb into the housing (the visual target 7 cm above the rim).
notes: >
  The ceiling hides the tool from above and the housing walls from the side: a clear view needs a view from
  below, within about 60 degrees of vertical. The manipulator's own wrist and forearm are below the tool and
  block the straight-up view.
expected_view_direction: [0.0, 0.0, -1.0]
# The manipulator's task configuration per robot pair (rad), found with `vpsc-scene-check solve` for the
# tool link at (0.50, -0.30, 0.62) / (0.50, -0.30, 0.67) m, pointing up (UR5 / Jaco).
manipulator_configurations:
  ur5_sawyer: [-0.7288, -1.3663, 1.4124, -1.6168, 1.5704, -0.8420]
  jaco7_pair: [1.0595, 1.8577, -1.3771, 4.3928, -1.9049, 1.4843, 4.8615]
# A collision-free camera-arm start for the live graph (vpsc-robot-sim), where the pair file's own start
# collides with this scene (found by seeded random sampling, >= 4 cm from the scene).
camera_arm_configurations:
  ur5_sawyer: [-0.8534, -0.8378, 2.6667, 2.0408, -2.0365, 0.3468, 0.6167]
objects:
  - {name: table, type: box, pose: {xyz: [0.45, -0.45, -0.38], rpy: [0, 0, 0]}, size: [1.5, 1.9, 0.76]}  # a solid bench down to the floor
  - {name: ceiling, type: box, pose: {xyz: [0.3, -0.5, 0.925], rpy: [0, 0, 0]}, size: [2.4, 2.6, 0.05]}
  - {name: housing_wall_front, type: box, pose: {xyz: [0.38, -0.30, 0.78], rpy: [0, 0, 0]}, size: [0.01, 0.24, 0.24]}
  - {name: housing_wall_back, type: box, pose: {xyz: [0.62, -0.30, 0.78], rpy: [0, 0, 0]}, size: [0.01, 0.24, 0.24]}
  - {name: housing_wall_left, type: box, pose: {xyz: [0.50, -0.42, 0.78], rpy: [0, 0, 0]}, size: [0.24, 0.01, 0.24]}
  - {name: housing_wall_right, type: box, pose: {xyz: [0.50, -0.18, 0.78], rpy: [0, 0, 0]}, size: [0.24, 0.01, 0.24]}
  - {name: socket, type: cylinder, pose: {xyz: [0.50, -0.30, 0.86], rpy: [0, 0, 0]}, radius: 0.025, length: 0.08}
