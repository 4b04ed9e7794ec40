# The soak's operator (launch-scripts/soak.sh plays it with vpsc-operator-sim --loop): the box demo's moves
# (box_demo.yaml says what each does; same frames and units) as a closed loop. The demo ends with the tool
# lifted, so on loop each play left the manipulator's goal 6 cm further towards the camera, until it lay in
# the box's walls (EE error p95 285 mm after 10 minutes). Here each play ends with both hands where it
# started and the motion made with the clutch held adds up to nothing (tests/unit/test_scenario.cpp checks
# both): the tool goes out of the box, along the rim and back the same way, down in where it came out, and
# the last lift is taken back down. The way back retraces the way out because the mapper moves the goal in
# the camera's current view: a path that encloses an area (the demo's out, along, in, back) meets a camera
# that has turned in between and ends further off (~15 mm a play here, ~7 mm retraced;
# docs/reliability.md#soak-run-launch-scriptssoaksh).
name: box_loop
description: >
  The box demo as a closed loop: the tool lifted out of the box, along the rim and back, down into the box,
  a camera nudge, a look to the left in exploration mode, a last lift and back down to where it started.
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.2, 1.0, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 2.0, clutch: true}
  - {t: 5.0, right: {position: [0.2, 1.0, -0.18]}}         # out of the box, towards the camera
  - {t: 8.0, right: {position: [0.28, 1.0, -0.18]}}        # along the rim
  - {t: 9.0, right: {position: [0.28, 1.0, -0.18]}}
  - {t: 12.0, right: {position: [0.2, 1.0, -0.18]}}        # back along the rim
  - {t: 13.0, right: {position: [0.2, 1.0, -0.18]}}
  - {t: 16.0, right: {position: [0.2, 1.0, -0.3]}}         # back down into the box
  - {t: 16.5, clutch: false}
  - {t: 17.0, nudge: true}                                  # push the camera in
  - {t: 18.0, left: {position: [-0.2, 1.0, -0.4]}}
  - {t: 19.5, left: {position: [-0.2, 1.0, -0.4]}}
  - {t: 20.0, nudge: false, left: {position: [-0.2, 1.0, -0.3]}}
  - {t: 21.0, exploration_button: true}                     # exploration on
  - {t: 21.2, exploration_button: false}
  - {t: 22.5, left: {rpy: [0, 0.5, 0]}}                     # look left
  - {t: 25.0, left: {rpy: [0, 0.5, 0]}}
  - {t: 26.0, left: {rpy: [0, 0, 0]}}
  - {t: 27.0, exploration_button: true}                     # exploration off
  - {t: 27.2, exploration_button: false}
  - {t: 29.0, clutch: true}
  - {t: 31.5, right: {position: [0.2, 1.0, -0.24]}}        # bring the tool up a little, rest ...
  - {t: 33.0, right: {position: [0.2, 1.0, -0.24]}}
  - {t: 35.5, right: {position: [0.2, 1.0, -0.3]}}         # ... and back down to where the play started
  - {t: 36.0, clutch: false}
  - {t: 37.0}
