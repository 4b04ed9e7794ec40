# vpsc-safety-gate: between the solver's vpsc/joint_commands and the arms (vpsc/safe_joint_commands). Paths are
# relative to this file; --pair / --scene override `pair` / `scene` (they must be the solver's).
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
rate_hz: 250                      # braking / holding commands per second while an arm is not following
joint_state_timeout_s: 0.1        # the measured configuration a (re)start uses must be this fresh
tracking_tolerance_rad: 0.25      # arms measured further than this from the safe command: hold there, latched
command_timeout_s: 0.05           # no command for an arm for this long (gate clock): it brakes and holds
max_command_age_s: 0.1            # a command stamped further than this from the gate's wall clock is stale
velocity_tolerance: 1.05          # x the URDF velocity limit x the command's time step
min_step_time_s: 0.001            # the time step between commands (their stamps) is taken within these: the
max_step_time_s: 0.016            # solver's own cycle-time clamp (1 ms .. 2 / its rate)
acceleration_limit_rad_s2: 40.0   # per joint; the solver's bound (solver.yaml) is 20
velocity_change_tolerance_rad_s: 0.1  # always allowed (at 1 ms steps clock differences read as acceleration)
collision_clearance_m: 0.0        # closer than this (exact capsules, no solver margins) is a collision
latch:
  violations: 3                   # this many refused commands within window_s latch the gate until a reset
  window_s: 1.0
