# The ADC baseline (autonomous dynamic camera, the prior work the paper improves on; method notes section 5):
# the camera arm runs in its own optimisation and only reacts to the manipulator. The evaluation freezes the
# manipulator in this solver (DualArmSolver::setArmFrozen) and asks for a fixed 1.2 m camera distance; there are
# no cones, no search, no nudge. Everything but the objective set is solver.yaml's: this file names it as its
# base, and a top-level key given here replaces the base's key of that name whole (so `objectives` below is the
# complete set of this baseline, not a change to solver.yaml's). The public code's weights for this set.
extends: solver.yaml
objectives:
  ee_position:           {weight: 15.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  ee_orientation:        {weight: 14.5, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  joint_velocity:        {weight: 4.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  joint_acceleration:    {weight: 4.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  joint_jerk:            {weight: 0.01, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  collision:             {weight: 1.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  camera_upright:        {weight: 10.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  manipulator_occlusion: {weight: 0.5, groove: {t: 0.0, d: 2, c: 1.1, f: 0.4, g: 2}}
  look_at:               {weight: 10.0, groove: {t: 0.0, d: 2, c: 0.1, f: 10.0, g: 2}}
  camera_distance:       {weight: 3.0, groove: {t: 0.0, d: 2, c: 0.5, f: 35.0, g: 2}}
  keep_apart:            {weight: 2.0, groove: {t: 0.0, d: 2, c: 1.1, f: 0.4, g: 2}}
