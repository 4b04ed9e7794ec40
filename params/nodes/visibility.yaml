# vpsc-visibility. Paths are relative to this file; --pair / --scene override them.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
backend: ray_cast             # ray_cast (simulation: geometry) | marker (ArUco on vpsc/camera/image)
max_rate_hz: 125             # reports per second (on the newest joint states; none without new ones)
joint_state_timeout_s: 0.2   # no joint states for this long: stop reporting (the arbiter times out)
marker:                      # the marker backend; the markers (dictionary, side, ids) are the pair file's
  min_side_px: 10            # a marker smaller in the image is not trusted: reported as not visible
  arm_occlusion: true        # a seen marker counts only if both arms' own links (robot model, joint states)
                             # leave the tool in view -- the robots are known, the scene is not
