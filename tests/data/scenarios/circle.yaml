# Integration test: the hand circles (4 cm radius, in the screen plane) with the clutch held, for 40 s, so
# the manipulator keeps moving.
name: circle
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.20, 1.00, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 0.3, clutch: true}
  - {t: 1.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 2.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 3.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 4.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 5.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 6.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 7.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 8.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 9.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 10.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 11.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 12.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 13.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 14.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 15.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 16.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 17.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 18.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 19.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 20.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 21.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 22.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 23.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 24.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 25.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 26.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 27.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 28.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 40.0, clutch: false}
