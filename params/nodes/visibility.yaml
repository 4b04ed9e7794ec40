# vpsc-visibility. Paths are relative to this file; --pair / --scene override them.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
backend: ray_cast             # ray_cast (simulation: geometry) | marker (ArUco on vpsc/camera/image)
max_rate_hz: 125             # reports per second (on the newest joint states; none without new ones)
joint_state_timeout_s: 0.2   # no joint states for this long: stop reporting (the arbiter times out)
marker:                      # the marker backend: the ArUco marker on the manipulator's end effector
  dictionary: DICT_4X4_50
  id: 7
  side_m: 0.05               # its black square, m
  min_side_px: 10            # smaller in the image: not trusted, reported as not visible
