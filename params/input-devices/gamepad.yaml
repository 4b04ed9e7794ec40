# vpsc-input-device --device gamepad: an Xbox-style pad through SDL2's game-controller API, mapped as the
# browser console maps a gamepad (docs/operator.md#gamepad-xbox-style-standard-mapping), so a pad behaves the
# same in both. Every key: docs/components/input-device.md. Tracking frame: x right, y up, z towards the
# operator. SDL's sticks read +1 right and +1 down.
device: gamepad
rate_hz: 90                  # packets per second (the mapper's input rate)
max_step_s: 0.1              # a longer tick (a stalled loop) is integrated as this long
translation:                 # tracking axis <- signed sum of device axes, each past its dead zone
  x: "+leftx"                # left stick right -> right hand right
  y: "+righttrigger -lefttrigger"   # RT up, LT down
  z: "+lefty"                # left stick up (SDL -1) -> -z: away from the operator
rotation:                    # turning about tracking x, y, z
  x: "-righty"               # right stick up -> pitch up
  y: "-rightx"               # right stick right -> yaw right (about -y)
  z: none
dead_zone: 0.15              # of full deflection; radial for the stick pairs below, per axis for the triggers
radial_pairs: ["leftx lefty", "rightx righty"]
translation_speed_m_s: [0.25, 0.25, 0.25]   # at full deflection, per tracking axis
rotation_rate_rad_s: [1.5, 1.5, 1.5]        # at full deflection, about each tracking axis
max_hand_speed_m_s: 1.0      # no hand faster; at most 2 (the mapper disengages above 5 m/s between receive times)
max_turn_rate_rad_s: 6.283   # no hand turns faster
nudge_limit_m: 0.15          # the camera nudge's reach per axis (the mapper's full nudge)
nudge_return_speed_m_s: 0.5  # the nudge springs back at this once released
look_limit_rad: 0.6          # the look-around's reach (the mapper's full look-around is 0.5)
look_rate_rad_s: 1.0         # the D-pad's look-around turning rate
buttons:                     # SDL's button names; "none" for no button (not for the clutch)
  clutch: rightshoulder      # RB held: the tool follows
  nudge: leftshoulder        # LB held: the left stick and triggers nudge the camera, the right stick turns it
  exploration: y             # each press toggles exploration
  look_left: dpleft
  look_right: dpright
  look_up: dpup
  look_down: dpdown
