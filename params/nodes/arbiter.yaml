# vpsc-arbiter. Paths are relative to this file; --pair / --scene override `pair` / `scene`.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
viewpoint: ../viewpoint.yaml   # cones, distance, nudge, exploration, viewpoint search and recovery
rate_hz: 125                   # viewpoint goals per second
visibility_timeout_s: 0.25     # no visibility report for this long: assume visible (search off), warn
operator_timeout_s: 0.25       # no nudge / exploration command for this long: none
joint_state_timeout_s: 0.2     # no joint states for this long: stop publishing (the solver holds)
seed: 1                        # the recovery planner's random samples
