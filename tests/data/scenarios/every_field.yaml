# The Wine test (tests/integration/windows_wine.sh): 3 s that set every field of the packet -- both hands
# moving and turning (linear positions, slerped orientations), the clutch, the nudge, one exploration press,
# the left hand's tracking lost and back -- so that the Windows and the Linux vpsc-input-send are compared on
# all of them.
name: every_field
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.2, 1.0, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 0.3, clutch: true}
  - {t: 1.2, right: {position: [0.27, 1.03, -0.25], rpy: [0.1, -0.2, 0.3]}, left: {rpy: [0, 0.4, 0]}}
  - {t: 1.4, clutch: false, nudge: true}
  - {t: 1.9, left: {position: [-0.2, 0.95, -0.36], rpy: [-0.15, 0.4, 0.05]}}
  - {t: 2.0, nudge: false, exploration_button: true}
  - {t: 2.2, exploration_button: false, left: {tracked: false}}
  - {t: 2.5, left: {tracked: true, position: [-0.21, 1.0, -0.3]}}
  - {t: 3.0, right: {position: [0.25, 1.01, -0.28], rpy: [0, 0, 0.5]}}
