# vpsc-robot-sim: both arms, simulated (the stand-in for the arm drivers). Paths are relative to this file;
# --pair / --scene on the command line override `pair` / `scene`.
pair: ../pairs/ur5_sawyer.yaml
scene: ../scenes/box.yaml
command_topic: vpsc/safe_joint_commands  # behind vpsc-safety-gate; vpsc/joint_commands: the solver's, unchecked
rate_hz: 500                 # integration steps per second
publish_rate_hz: 125         # joint states per second (per arm)
command_timeout_s: 0.1       # no command for this long (this process's clock): hold position
max_command_offset_rad: 0.5  # a command further than this from the arm is refused (a jump), as real servos do
collision_check_rate_hz: 50  # collision checks of the simulated arms per second (0: off)
start:                       # per arm: auto (the scene file's configuration for the pair if it has one,
  manipulator: auto          # else the pair file's start) | scene | pair. A start in collision is refused.
  camera_arm: auto
