name: tabletop_occluder
description: >
  Both arms stand on a table top (z = 0 in the world frame). A 30 cm tall block stands between the camera arm
  and the manipulator's workspace: a camera placed low on the camera arm's side loses sight of the tool behind
  it. A thin post and a lamp stand off to the sides.
objects:
  - name: table
    type: box
    pose: {xyz: [0.45, -0.45, -0.03], rpy: [0, 0, 0]}
    size: [1.5, 1.9, 0.06]
  - name: occluder
    type: box
    pose: {xyz: [0.55, -0.62, 0.15], rpy: [0, 0, 0.3]}
    size: [0.12, 0.12, 0.30]
  - name: post
    type: cylinder
    pose: {xyz: [1.0, 0.25, 0.25], rpy: [0, 0, 0]}
    radius: 0.04
    length: 0.5
  - name: lamp
    type: sphere
    pose: {xyz: [0.9, -1.1, 0.9], rpy: [0, 0, 0]}
    radius: 0.1
