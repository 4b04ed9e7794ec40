# vpsc-safety-gate: between the solver's vpsc/joint_commands and the arms (vpsc/safe_joint_commands). Paths are
# relative to this file; --pair / --scene override `pair` / `scene` (they must be the solver's).
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
rate_hz: 250                      # braking / holding commands per second; its period (4 ms) is the shortest
                                  # window real-time velocity and acceleration are measured over
joint_state_timeout_s: 0.1        # the measured configuration a (re)start uses must be this fresh
tracking_tolerance_rad: 0.25      # arms measured further than this from the last command sent: latched,
                                  # sending nothing (the drivers' own timeout holds the arms where they are)
consistent_joint_states: 3        # a sample that jumps beyond the velocity limit is believed only once this
                                  # many in a row agree; a (re)start needs this many consistent samples
joint_state_jitter_s: 0.02        # stamp spacing counts as elapsed time up to receive spacing + this
rest_velocity_rad_s: 0.05         # a reset needs the measured arms slower than this
rejoin_grace_s: 0.25              # a sender taken up after a hold: its motion faults only hold for this long
                                  # (the solver re-syncs once it sees the hold on vpsc/safety_status)
reset_tolerance_rad: 0.02         # a reset of a gate still sending keeps its configuration: the joint states
                                  # must agree with it within this
command_timeout_s: 0.05           # no command for an arm for this long (gate clock): it brakes and holds
max_command_age_s: 0.1            # a command stamped further than this from the gate's wall clock is stale
velocity_tolerance: 1.05          # x the URDF velocity limit x the command's time step
min_step_time_s: 0.001            # the sender's step between commands (their stamps) is at least this
max_step_time_s: 0.016            # the first command from a held arm moves at most this long a step's worth
                                  # (the solver's longest cycle, 2 / its rate)
acceleration_limit_rad_s2: 40.0   # per joint; the solver's bound (solver.yaml) is 20
velocity_change_tolerance_rad_s: 0.1  # always allowed (at 1 ms steps clock differences read as acceleration)
collision_clearance_m: 0.0        # closer than this (exact capsules, no solver margins) is a collision
latch:
  violations: 3                   # this many refused commands within window_s latch the gate until a reset
  window_s: 1.0
