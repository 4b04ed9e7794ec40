# vpsc-monitor (read-only observer). Paths are relative to this file; --pair / --scene override them.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
collision_check_rate_hz: 50   # its own collision check of the measured joint states
status_period_s: 0.5          # live status line period
