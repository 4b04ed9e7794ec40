# Two-host benchmark (launch-scripts/bench-two-hosts.sh): 6 s idle while DDS discovers across the link,
# then the hand circles (4 cm radius, clutch held) for 40 s, as tests/data/scenarios/circle.yaml.
name: two_hosts_circle
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.20, 1.00, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 6.0}
  - {t: 6.3, clutch: true}
  - {t: 7.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 8.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 9.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 10.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 11.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 12.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 13.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 14.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 15.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 16.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 17.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 18.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 19.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 20.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 21.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 22.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 23.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 24.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 25.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 26.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 27.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 28.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 29.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 30.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 31.0, right: {position: [0.24, 1.04, -0.3]}}
  - {t: 32.0, right: {position: [0.20, 1.08, -0.3]}}
  - {t: 33.0, right: {position: [0.16, 1.04, -0.3]}}
  - {t: 34.0, right: {position: [0.20, 1.00, -0.3]}}
  - {t: 46.0, clutch: false}
