# vpsc-input-mapper. Paths are relative to this file; --pair overrides `pair`.
pair: ../pairs/ur5_sawyer.yaml
rate_hz: 125                 # when operator samples pause (3 periods), the held EE goal is republished this often
input_timeout_s: 0.25        # no operator sample for this long (this process's clock): disengage, hold
joint_state_timeout_s: 0.2   # the camera frame comes from the joint states: stale -> hold
mapping:
  translation_scale: 1.0     # EE metres per hand metre
  rotation_scale: 1.0        # EE radians per hand radian (0: position only)
  nudge_full_scale_m: 0.15   # camera-hand offset from the trigger press giving a full nudge
  nudge_deadband_m: 0.01
  exploration_full_scale_rad: 0.5   # camera-hand rotation from the toggle giving full look-around speed
  exploration_deadband_rad: 0.05
  max_hand_speed_m_s: 5.0    # faster between two samples: a tracking glitch, disengage
