# vpsc-input-device --device spacemouse: a 3Dconnexion SpaceMouse through libspnav and spacenavd (Linux).
# Every key: docs/components/input-device.md. spacenavd's frame: x right, y up, z INTO the screen; the
# tracking frame's z points towards the operator, hence the "-z" terms.
device: spacemouse
rate_hz: 90                  # packets per second (the mapper's input rate)
max_step_s: 0.1              # a longer tick (a stalled loop) is integrated as this long
translation:                 # tracking axis <- signed sum of device axes, each past its dead zone
  x: "+x"                    # cap pushed right -> right hand right
  y: "+y"                    # cap pulled up -> up
  z: "-z"                    # cap pushed forward (spacenavd +z) -> -z: away from the operator
rotation:                    # turning about tracking x, y, z
  x: "+rx"
  y: "+ry"
  z: "-rz"                   # spacenavd's z is the tracking frame's -z
dead_zone: 0.05              # of full scale, per axis (the cap rests close to zero)
translation_speed_m_s: [0.25, 0.25, 0.25]   # at full deflection, per tracking axis
rotation_rate_rad_s: [1.5, 1.5, 1.5]        # at full deflection, about each tracking axis
max_hand_speed_m_s: 1.0      # no hand faster; at most 2 (the mapper disengages above 5 m/s between receive times)
max_turn_rate_rad_s: 6.283   # no hand turns faster
nudge_limit_m: 0.15          # the camera nudge's reach per axis (the mapper's full nudge)
nudge_return_speed_m_s: 0.5  # the nudge springs back at this once released
look_limit_rad: 0.6          # the look-around's reach (the mapper's full look-around is 0.5)
look_rate_rad_s: 1.0         # unused here: no look buttons
buttons:                     # spacenavd's button numbers; "none" for no button (not for the clutch)
  clutch: "0"                # left button held: the tool follows
  nudge: "1"                 # right button held: the cap nudges and turns the camera
  exploration: none          # a 2-button SpaceMouse has none left: a bigger model's "2", or the console
  look_left: none
  look_right: none
  look_up: none
  look_down: none
spacemouse:
  full_scale: 350            # raw spacenavd units that count as full deflection
  max_buttons: 16            # buttons "0" .. "15"
  reconnect_interval_s: 1.0  # how often a lost spacenavd is looked for again
