// vpsc-camera-capture: a real camera (V4L2 / USB webcam through OpenCV's VideoCapture) on vpsc/camera/image,
// so that vpsc-visibility's marker backend runs unchanged on hardware. Device, resolution and rate from its
// params; a clear error when the device is absent or delivers another resolution.
#include <opencv2/videoio.hpp>

#include "camera_capture_params.hpp"
#include "image.hpp"
#include "node.hpp"
#include "vpsc/cli.hpp"
#include "vpsc/errors.hpp"

namespace {

using namespace vpsc;

cli::Command commandLine(node::CommonOptions& o) {
  return node::commandLine(
      {"vpsc-camera-capture",
       "",
       "A V4L2 / USB camera -> vpsc/camera/image (bgr8). Params (params/nodes/camera-capture.yaml): device\n"
       "(/dev/videoN), width, height (the robot pair's camera intrinsics), rate_hz.",
       {}},
      node::kUsesNone, &o);
}

int run(const node::CommonOptions& options) {
  const YamlMap m = YamlMap::loadFile(options.params_file);
  const CameraCaptureNodeParams p = CameraCaptureNodeParams::load(m);
  const std::string& device = p.device;
  const int width = p.width_px, height = p.height_px;
  const double rate_hz = p.rate_hz;
  cv::VideoCapture camera(device, cv::CAP_V4L2);
  if (!camera.isOpened()) {
    throw std::runtime_error("camera device '" + device + "' (" + m.where("device") +
                             ") cannot be opened: absent, busy or not permitted (see ls -l /dev/video*)");
  }
  camera.set(cv::CAP_PROP_FRAME_WIDTH, width);
  camera.set(cv::CAP_PROP_FRAME_HEIGHT, height);
  camera.set(cv::CAP_PROP_FPS, rate_hz);
  dds::Participant participant;
  node::StatusReporter status(participant);
  dds::Writer<vpsc_msgs_Image> images(participant, dds::topics::kCameraImage);
  node::info("capturing " + device + " at " + std::to_string(width) + "x" + std::to_string(height) +
             " on DDS domain " + std::to_string(participant.domain()));
  cv::Mat frame;
  while (!dds::shutdownRequested()) {
    if (!camera.read(frame) || frame.empty()) {
      status.set(vpsc_msgs_STATUS_ERROR, "no frame from " + device);
      status.tick();
      continue;
    }
    if (frame.cols != width || frame.rows != height || camera::encodingOf(frame) != "bgr8") {
      throw std::runtime_error(device + " delivers " + std::to_string(frame.cols) + "x" +
                               std::to_string(frame.rows) + " frames, not the configured " +
                               std::to_string(width) + "x" + std::to_string(height) + " bgr8 (" +
                               m.where("width") + "; the marker detector needs the intrinsics' size)");
    }
    vpsc_msgs_Image msg{};
    node::fillHeader(msg.header, "camera_optical", node::nowStamp());
    msg.width = static_cast<uint32_t>(width);
    msg.height = static_cast<uint32_t>(height);
    node::copyString(msg.encoding, "bgr8");
    msg.step = static_cast<uint32_t>(frame.step);
    msg.data = {static_cast<uint32_t>(frame.step * frame.rows),
                static_cast<uint32_t>(frame.step * frame.rows), frame.data, false};
    images.write(msg);
    status.countCycle();
    status.set(vpsc_msgs_STATUS_OK, "capturing");
    status.tick();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  vpsc::node::CommonOptions options;
  const vpsc::cli::Command command = commandLine(options);
  return vpsc::node::runMain("vpsc-camera-capture", vpsc::cli::help(command),
                             [&] { return vpsc::cli::parse(command, argc, argv) ? run(options) : 0; });
}
