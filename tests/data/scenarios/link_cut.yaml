# The two-host test (tests/integration/two_hosts_netns.sh): idle while DDS discovers across the link, then
# clutch and 10 cm to the right; the test cuts the link at about t = 10.5 s for 2 s while the hand moves on
# (those 5 cm must not reach the arm); the hand then rests, clutched, until the operator re-clutches at 17 s
# and moves 5 cm more. The long rest lets the cut come up to 4 s late on a busy machine and still end
# before the re-clutch.
name: link_cut
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.2, 1.0, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 6.0}
  - {t: 6.5, clutch: true}
  - {t: 9.5, right: {position: [0.3, 1.0, -0.3]}}
  - {t: 10.5}
  - {t: 12.0, right: {position: [0.35, 1.0, -0.3]}}
  - {t: 16.5, clutch: false}
  - {t: 17.0, clutch: true}
  - {t: 19.5, right: {position: [0.40, 1.0, -0.3]}}
  - {t: 20.5}
