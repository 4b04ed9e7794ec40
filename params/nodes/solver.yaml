# vpsc-solver. Paths are relative to this file; --pair / --scene override `pair` / `scene`.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
solver: ../solver.yaml          # objectives, weights, budgets (its update_rate_hz is replaced by rate_hz)
rate_hz: 125                    # timer: cycles per second, 10-1000. ee_goal: the cycle rate while no goals arrive
trigger: ee_goal                # ee_goal: a cycle as soon as a new EE goal arrives (lowest latency; the velocity
                                # clamp uses the real time since the previous command) | timer: fixed rate_hz
ee_goal_timeout_s: 0.25         # no EE goal for this long (this process's clock): hold position
viewpoint_goal_timeout_s: 0.25
joint_state_timeout_s: 0.1
resync_tolerance_rad: 0.1       # arms this far from the last command: restart from the measured joints
