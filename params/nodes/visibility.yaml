# vpsc-visibility (ray casting). Paths are relative to this file; --pair / --scene override them.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
max_rate_hz: 125             # reports per second (on the newest joint states; none without new ones)
joint_state_timeout_s: 0.2   # no joint states for this long: stop reporting (the arbiter times out)
