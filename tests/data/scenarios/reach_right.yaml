# Integration test: clutch, move the hand 10 cm to the right (on the screen) in 2 s, hold, release.
name: reach_right
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.2, 1.0, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 0.5, clutch: true}
  - {t: 2.5, right: {position: [0.3, 1.0, -0.3]}}
  - {t: 4.0, clutch: false}
  - {t: 4.5}
