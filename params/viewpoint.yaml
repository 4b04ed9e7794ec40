# Viewpoint arbiter parameters (paper section IV; method notes section 3). Every key is required, unknown keys
# are errors; rates are per second of update time, so they do not depend on the update rate.
inner_cone_rad: 0.2             # r_i: views closer than this to the manipulation axis are blocked by the tool
outer_cone:
  default_rad: 0.6              # r_o at start and after reset
  max_rad: 1.3                  # r_o never grows beyond this
  grow_rate_rad_s: 0.25         # while the end effector is visible, r_o grows (the operator gets slack)
  shrink_rate_rad_s: 0.8        # while it is not, r_o shrinks towards r_i (towards the approach direction)
goal_distance:
  default_m: 0.8                # d at start; d relaxes back to it while visible
  min_m: 0.4                    # d never shrinks below this
  max_m: 1.2                    # a nudge away from the target never sets d beyond this
  shrink_rate_m_s: 0.25         # while not visible with r_o = r_i, d shrinks (the camera moves closer)
  relax_rate_m_s: 0.1           # while visible, d returns towards default_m
nudge:
  outer_cone_rate_rad_s: 0.5    # while nudging, r_o grows at this rate (up to max_rad)
  release_s: 0.1                # nudging ends this long after the last non-zero nudge input
  max_norm: 1.0                 # nudge inputs longer than this are scaled down to it
exploration:
  target_speed_m_s: 0.4         # look-at point speed at full input (|input| = 1)
  max_target_distance_m: 2.0    # the look-at point stays within this distance of the end effector
  exit_duration_s: 1.0          # on exit the look-at point returns to the end effector over this time
# The ray-cast viewpoint search (not in the paper; it replaces the paper's assumption that the manipulator's
# approach direction is free, its stated limitation): while the end effector is hidden in auto mode, candidate
# viewpoints on spheres around the visual target are ray cast and the camera is pulled to the cheapest visible
# one (the camera_position term); the cones are widened to admit it.
viewpoint_search:
  enabled: true
  period_s: 0.25                # a new candidate this often while hidden
  hold_visible_s: 0.5           # the candidate is released after the end effector was visible this long
  cone_margin_rad: 0.1          # the cones admit the candidate's direction with this margin
  directions: 256               # sample directions per radius (Fibonacci sphere)
  radii_m: [0.45, 0.6, 0.8]     # candidate distances from the visual target, within goal_distance [min, max]
  approach_weight_m_per_rad: 0.3  # cost = travel (m) + this * angle from the approach direction (rad)
  clearance_m: 0.06             # candidates this close to the scene are skipped ...
  arm_clearance_m: 0.06         # ... or this close to the manipulator or the camera arm's base links
  reach_fraction: 0.85          # of the camera arm's chain length, measured from its first joint
  robust_offset_m: 0.05         # the view must also hold from 4 points this far around a candidate (no slivers)
  wrist_length_m: 0.15          # the camera arm's wrist behind a candidate must be clear too (this long, m)
  stall_s: 1.0                  # when the camera has not moved stall_progress_m in this long, the candidate is
  stall_progress_m: 0.03        #   given up (the arm cannot get there from here) ...
  avoid_radius_m: 0.15          #   and the next searches skip candidates this close to it
  recovery:                     # when the search is stuck: a planned joint-space path to a posture that sees
    after_stalls: 2             #   the end effector, after this many given-up candidates (0: not on stalls)
    after_hidden_s: 3.0         #   ... or after the end effector was hidden this long without one (0: not)
    stall_progress_rad: 0.02    # a path is given up (and re-planned from where the arm is, avoiding its
                                #   posture) when the joint distance left along it does not shrink by this in
                                #   stall_s
    carrot_rad: 0.3             # the camera arm is pulled to the point this far along the path (joint space)
    goals: 32                   # the path may end at any of the library postures this quickest to reach,
    attempts: 3                 #   plans made from other samples; the quickest at the velocity limits is kept
    local_postures: 4           #   or at up to this many found by IK from the arm's joints (reachable where
    local_tries: 24             #   random ones are not), trying this many views nearest the camera
    postures:                   # the library of postures that see the end effector (seeded): inverse
      view_directions: 512      #   kinematics to the upright views a free camera has on spheres of these
      view_radii_m: [0.35, 0.45, 0.6, 0.8]  # radii around the visual target (directions per radius) ...
      ik_seeds: 8               #   from this many random starts per view, ...
      samples: 2000             #   then this many random camera-arm configurations
      min_separation_rad: 0.3   #   postures closer than this in joint space count as one
      max: 32                   #   at most this many kept (at most 64)
      clearance_m: 0.03         #   camera arm from the scene and the manipulator (the manipulator's own
      self_clearance_m: 0.005   #   pairs do not count) and between the camera arm's links
      max_upright_error: 0.1    #   |image right . world up| at most this
    planner:                    # RRT-Connect in the camera arm's joint space, manipulator fixed
      clearance_m: 0.03         #   kept along the whole path, the same two kinds (each at most half the
      self_clearance_m: 0.005   #   start's own)
      min_manipulability: 0.02  #   camera arm's sqrt(det J J^T) at its tip, everywhere on the path and at the
                                #   postures: keep it above solver.yaml's manipulability_min.camera_arm (the
                                #   solver will not cross a singularity)
      extend_rad: 0.3           #   longest tree edge (each joint scaled by the mean velocity limit over its own)
      resolution_rad: 0.03      #   edges are collision-checked at this joint spacing
      max_iterations: 20000     #   then the plan fails and the search goes on
      shortcut_rounds: 200      #   random shortcuts on the found path
  path:                         # free-space paths for the camera (a voxel grid over the camera arm's reach)
    enabled: true               # rank candidates by path length and lead the camera along the path
    cell_m: 0.08
    clearance_m: 0.08           # cells this close to the scene or the manipulator cost occupied_cost_factor
    occupied_cost_factor: 20.0  #   times their length
    carrot_m: 0.25              # the camera is pulled to the point this far along the path
# Per mode, the solver objective weights that replace params/solver.yaml's while the mode is active (terms not
# named keep their solver.yaml weight). auto: no nudge term (with g = 0 it would only hold the camera still).
# exploration: the public code's set -- look-at 2, upright 10, collision 2 -- with the search terms off.
# recovery (auto mode while a recovery path is followed): the path term leads; the view terms, which pulled the
# arm into the dead end, are off (the path ends at a posture that sees the end effector, upright).
weights:
  auto: {camera_nudge: 0.0}
  nudge: {}
  exploration: {look_at: 2.0, collision: 2.0, camera_upright: 10.0, cone_outer: 0.0, cone_inner: 0.0,
                camera_distance: 0.0, manipulator_occlusion: 0.0, camera_nudge: 0.0, scene_occlusion: 0.0,
                camera_position: 0.0, camera_posture: 0.0}
  recovery: {camera_posture: 20.0, look_at: 0.0, camera_upright: 1.0, cone_outer: 0.0, cone_inner: 0.0,
             camera_distance: 0.0, manipulator_occlusion: 0.0, camera_nudge: 0.0, scene_occlusion: 0.0,
             camera_position: 0.0}
