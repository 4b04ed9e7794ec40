# Integration test of demo.sh: 6 s -- lift the tool, a short nudge.
name: short_demo
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.2, 1.0, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 0.5, clutch: true}
  - {t: 2.5, right: {position: [0.2, 1.05, -0.3]}}
  - {t: 3.0, clutch: false, nudge: true}
  - {t: 4.0, left: {position: [-0.2, 1.0, -0.35]}}
  - {t: 4.5, nudge: false}
  - {t: 6.0}
