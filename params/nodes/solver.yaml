# vpsc-solver. Paths are relative to this file; --pair / --scene override `pair` / `scene`.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
solver: ../solver.yaml          # objectives, weights, budgets (its update_rate_hz is replaced by rate_hz)
rate_hz: 125                    # cycles per second, 10-1000 (sets the per-cycle velocity clamp)
trigger: ee_goal                # ee_goal: a cycle as soon as a new EE goal arrives (at most rate_hz; at
                                # rate_hz / 2 without goals) -- lowest latency | timer: fixed rate_hz
ee_goal_timeout_s: 0.25         # no EE goal for this long (this process's clock): hold position
viewpoint_goal_timeout_s: 0.25
joint_state_timeout_s: 0.1
resync_tolerance_rad: 0.1       # arms this far from the last command: restart from the measured joints
