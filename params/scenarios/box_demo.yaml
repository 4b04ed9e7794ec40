# The default demo operator (vpsc-operator-sim): ~30 s in the box scene. Poses are in the tracking frame of
# the input device -- x = operator's right, y = up, z = towards the operator -- in m and rad (roll, pitch, yaw
# about x, y, z); the mapper uses only their motion while the clutch is held, in the camera view's frame
# ("up" is up on the operator's screen, "towards you" is towards the camera). Between key frames positions
# are interpolated linearly and orientations by slerp; buttons switch at their key frame and stay until
# changed. `right` drives the manipulator (clutch), `left` the camera (nudge trigger, exploration toggle).
name: box_demo
description: >
  The tool starts inside the box. The operator lifts it out and moves it along the rim, reaches back in past
  the wall (the camera has to look over it), nudges the camera in, looks around in exploration mode and
  returns.
rate_hz: 90
keyframes:
  - {t: 0.0, right: {position: [0.2, 1.0, -0.3], rpy: [0, 0, 0]}, left: {position: [-0.2, 1.0, -0.3], rpy: [0, 0, 0]}}
  - {t: 2.0, clutch: true}
  - {t: 5.0, right: {position: [0.2, 1.0, -0.18]}}         # pull the hand 12 cm towards you: the tool comes up
                                                            # towards the camera, out of the box (the view is
                                                            # from above)
  - {t: 8.0, right: {position: [0.28, 1.0, -0.18]}}        # 8 cm to the right on the screen, along the rim
  - {t: 11.0, right: {position: [0.28, 1.0, -0.3]}}        # push away from you: back down into the box
  - {t: 13.0, right: {position: [0.2, 1.0, -0.3]}}
  - {t: 13.5, clutch: false}
  - {t: 14.0, nudge: true}                                  # trigger: push the camera in, towards the screen
  - {t: 15.0, left: {position: [-0.2, 1.0, -0.4]}}
  - {t: 16.5, left: {position: [-0.2, 1.0, -0.4]}}
  - {t: 17.0, nudge: false, left: {position: [-0.2, 1.0, -0.3]}}
  - {t: 18.0, exploration_button: true}                     # exploration on
  - {t: 18.2, exploration_button: false}
  - {t: 19.5, left: {rpy: [0, 0.5, 0]}}                     # turn the hand left: look left
  - {t: 22.0, left: {rpy: [0, 0.5, 0]}}
  - {t: 23.0, left: {rpy: [0, 0, 0]}}
  - {t: 24.0, exploration_button: true}                     # exploration off: the view returns to the tool
  - {t: 24.2, exploration_button: false}
  - {t: 26.0, clutch: true}
  - {t: 28.5, right: {position: [0.2, 1.0, -0.24]}}        # bring the tool up a little, and rest
  - {t: 29.0, clutch: false}
  - {t: 30.0}
