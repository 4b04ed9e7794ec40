# vpsc-camera-capture: a real camera on vpsc/camera/image (docs/components/camera-capture.md).
device: /dev/video_vpsc_absent
width: 1280           # must match the robot pair's camera intrinsics (params/pairs/*.yaml)
height: 720
rate_hz: 30
