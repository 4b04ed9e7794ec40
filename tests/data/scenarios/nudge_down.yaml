# Integration test: an occluding move. The camera hand holds the nudge trigger and moves 15 cm down (a full
# nudge towards the bottom of the screen) for 4 s: the camera, looking down into the box, is pushed down
# and sideways until a wall of the box hides the tool; then the trigger is released and the automatic mode
# has to find a view again.
name: nudge_down
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.2, 1.0, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 0.5, nudge: true}
  - {t: 1.0, left: {position: [-0.2, 0.85, -0.3]}}
  - {t: 5.0, left: {position: [-0.2, 0.85, -0.3]}}
  - {t: 5.1, nudge: false, left: {position: [-0.2, 1.0, -0.3]}}
  - {t: 6.0}
