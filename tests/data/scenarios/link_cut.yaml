# The two-host test (tests/integration/two_hosts_netns.sh): idle while DDS discovers across the link, then
# clutch and 10 cm to the right; the test cuts the link at about t = 10.5 s for 2 s while the hand moves on
# (those 5 cm must not reach the arm); the operator re-clutches at 13.5 s and moves 5 cm more.
name: link_cut
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.2, 1.0, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 6.0}
  - {t: 6.5, clutch: true}
  - {t: 9.5, right: {position: [0.3, 1.0, -0.3]}}
  - {t: 10.5}
  - {t: 12.0, right: {position: [0.35, 1.0, -0.3]}}
  - {t: 13.0, clutch: false}
  - {t: 13.5, clutch: true}
  - {t: 16.0, right: {position: [0.40, 1.0, -0.3]}}
  - {t: 17.0}
