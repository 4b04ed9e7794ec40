# Dual-arm solver parameters. Every key is required; unknown keys are errors. Units in the key names. (A file
# may instead say `extends: BASE.yaml` and give only the top-level keys it replaces: see adc.yaml.)
# Weights and Groove shapes (t, d, c, f, g) are the paper's / the public 2019 camera set
# (docs/solver.md#the-optimisation).
update_rate_hz: 125          # updates per second; the velocity clamp allows v_max / rate per update
max_evaluations: 30          # SLSQP objective evaluations per update (public code: 11; typically 10-20 used)
time_budget_ms: 2.0          # wall-clock cap per update
max_joint_acceleration_rad_s2: 20.0  # per joint; holds brake at it (the safety gate refuses above 40)
xtol_abs: 1.0e-5             # rad: stop when no joint moves more than this between iterations
xtol_rel: 0.0                # relative to |theta|, which is meaningless for joint angles: off
manipulability_min:          # floor on sqrt(det(J J^T)) at each arm's tip (SLSQP inequality constraint)
  manipulator: 0.01
  camera_arm: 0.01
collision:
  arm_arm_margin_m: 0.1      # the penalty starts when links of the two arms come closer than this
  self_margin_m: 0.03        # the same for two links of one arm (structurally close)
  scene_margin_m: 0.05       # the same for a link and a scene object
  clearance_m: 0.0           # a result with less clearance than this is a collision: the previous one is held
look_at:
  ray_length_m: 100.0        # gamma of eq. (5): length of the viewing segment
occlusion:
  sigma_m: 0.2               # width of exp(-d^2 / (2 sigma^2)) for objective 8
  scene_margin_m: 0.05       # scene_occlusion is active while the line of sight passes closer than this to an object
nudge:
  gain_m: 0.05               # lambda of eq. (4): metres the camera goal moves per update per unit nudge
# false: the viewpoint terms (look-at, cones, distance, occlusion) see the manipulator as it was at the previous
# update, so they steer the camera arm and never pull the end effector off the operator's goal. true: the
# paper's literal coupling (the viewpoint terms may move the manipulator, and on a 6-DOF arm its end effector).
viewpoint_moves_manipulator: false
# false: in the collision term, pairs of a manipulator link and a camera-arm link see the manipulator as it was
# at the previous update, so the camera arm yields and the end effector stays on the operator's goal. true: the
# paper's coupling (both arms pushed apart). Either way a result that would collide is held.
arm_collision_moves_manipulator: false
# The smoothness terms (velocity, acceleration, jerk) measure motion beyond what following the EE goal's own
# motion needs (damped least squares of the goal's motion since the last update, its speed capped at this value
# so goal jumps are still smoothed). 0: the paper's terms, which make the arm lag a moving goal by millimetres.
feedforward_max_speed_m_s: 0.5
objectives:
  ee_position:           {weight: 15.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  ee_orientation:        {weight: 14.5, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  joint_velocity:        {weight: 4.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  joint_acceleration:    {weight: 4.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  joint_jerk:            {weight: 0.01, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  collision:             {weight: 3.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  camera_upright:        {weight: 10.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  manipulator_occlusion: {weight: 1.0, groove: {t: 0.0, d: 2, c: 1.1, f: 0.4, g: 2}}
  look_at:               {weight: 10.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  cone_outer:            {weight: 2.0, groove: {t: -3.0, d: 60, c: 1.0e14, f: 1.0e-5, g: 10}}
  cone_inner:            {weight: 2.0, groove: {t: -3.0, d: 60, c: 1.0e14, f: 1.0e-5, g: 10}}
  camera_distance:       {weight: 3.0, groove: {t: 0.0, d: 2, c: 0.5, f: 35.0, g: 2}}
  camera_nudge:          {weight: 4.0, groove: {t: 0.0, d: 2, c: 0.5, f: 35.0, g: 2}}
  # Not in the paper: keeps the line of sight out of scene objects (objective 8 only covers the manipulator).
  scene_occlusion:       {weight: 3.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  # Not in the paper: pulls the camera to the ray-cast viewpoint search's candidate while one is active.
  camera_position:       {weight: 10.0, groove: {t: 0.0, d: 2, c: 0.5, f: 35.0, g: 2}}
  # Not in the paper: pulls the camera arm to the search's recovery posture (joint distance, rad) while active.
  camera_posture:        {weight: 10.0, groove: {t: 0.0, d: 2, c: 0.5, f: 35.0, g: 2}}
