# vpsc-camera-sim: the simulated arm camera on vpsc/camera/image (docs/components/camera-sim.md).
# Paths are relative to this file; --pair / --scene override them.
pair: ../../../params/pairs/ur5_sawyer.yaml
scene: ../../../params/scenes/box.yaml
image_size: [640, 480]       # not the 16:9 camera scaled
samples: 4                   # multisample anti-aliasing (1: none; 4 costs ~1.3x the time of 1 on llvmpipe)
rate_hz: 30                  # frames per second
joint_state_timeout_s: 0.2   # no joint states for this long: no images (a frozen view would lie)
snapshot_every_s: 5          # with --snapshots DIR: a PNG of the overlaid view this often
nice: 10                     # lower priority than the solver (0-19): a late frame costs less than a late command
