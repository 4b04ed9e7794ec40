// vpsc-bench-camera: how fast is the simulated camera, and how old is an image when it is used? A benchmark:
// it prints figures and never fails on them.
//  1. Render frames/s of camera::SceneRenderer (the box scene, the arm camera looking at the tool) at
//     640x480 and 1280x720, without and with 4x anti-aliasing; marker detection frames/s on those frames.
//  2. The live path on a private DDS domain: vpsc-robot-sim + vpsc-camera-sim + vpsc-visibility (marker
//     backend): capture (the camera's stamp, taken before rendering) -> image received by another process,
//     and capture -> visibility verdict received.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "vpsc/cli.hpp"
#include "marker_visibility.hpp"
#include "node.hpp"
#include "process.hpp"
#include "renderer.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/statistics.hpp"
#include "vpsc/visibility.hpp"

namespace {

using namespace vpsc;
using SteadyClock = std::chrono::steady_clock;

struct Options {
  long frames = 200;
  double seconds = 20.0;
  std::string params_dir = VPSC_PARAMS_DIR;
  std::string bin_dir;  ///< default: this program's folder
};

cli::Command commandLine(Options& o) {
  return {
      "vpsc-bench-camera",
      "",
      "Render and marker-detection frames/s at 640x480 and 1280x720, then the camera image's age over DDS\n"
      "(vpsc-camera-sim -> another process) and at the marker backend's verdict. A benchmark: it prints\n"
      "figures and never fails on them.",
      {cli::integer("--frames", "N", &o.frames, 10, 100000, "frames per render/detect measurement"),
       cli::number("--seconds", "S", &o.seconds, 1.0, 3600.0, "s", "how long to measure the live path"),
       cli::path("--params-dir", "DIR", &o.params_dir, "the params directory"),
       cli::path("--bin-dir", "DIR", &o.bin_dir, "where the component executables are")
           .defaultText("next to this program")}};
}

double nowMs(const vpsc_msgs_Time& stamp) {
  const double then_ns = double(stamp.sec) * 1e9 + double(stamp.nanosec);
  return (double(dds_time()) - then_ns) * 1e-6;
}

void printRow(const char* what, std::vector<double> v) {
  std::printf("  %-52s %8zu %9.2f %9.2f %9.2f\n", what, v.size(), percentile(v, 0.5, -1.0),
              percentile(v, 0.99, -1.0), percentile(v, 1.0, -1.0));
}

int run(const Options& options) {
  const long frames = options.frames;
  const double seconds = options.seconds;
  const std::string& params_dir = options.params_dir;
  const std::string& bin_dir = options.bin_dir;
  char host[64] = "";
  gethostname(host, sizeof host - 1);
  std::printf("vpsc-bench-camera on %s (%ld cores)\n", host, sysconf(_SC_NPROCESSORS_ONLN));

  // 1. In process: the box scene at the camera arm's start, looking at the tool from above.
  RobotPair pair = RobotPair::loadFile(params_dir + "/pairs/ur5_sawyer.yaml");
  const Scene scene = Scene::loadFile(params_dir + "/scenes/box.yaml");
  std::printf("  %-28s %14s %14s %11s\n", "frame", "render fps", "(ms/frame)", "detect fps");
  std::string gl_renderer;
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{640, 480}, {1280, 720}}) {
    // 640x480 is 4:3: a camera with that image and the pair's diagonal field of view.
    pair.camera_intrinsics.width_px = w;
    pair.camera_intrinsics.height_px = h;
    DualArmKinematics kin(pair);
    Eigen::VectorXd q = pair.startConfiguration();
    q.head(pair.manipulatorDof()) = scene.manipulatorConfiguration(pair);
    kin.update(q);
    // 0.4 m from the tool, 50 degrees above marker 0's normal: the marker in view over the box's wall.
    Eigen::Isometry3d X_W_tip = Eigen::Isometry3d::Identity();
    X_W_tip.linear() = kin.R_W_tip;
    X_W_tip.translation() = kin.p_W_tip;
    const Eigen::Isometry3d X_W_marker = X_W_tip * pair.markers.placements[0].X_tip_marker;
    const Eigen::Vector3d out = X_W_marker.linear().col(2);
    const Eigen::Vector3d p =
        X_W_marker.translation() + 0.4 * (std::cos(0.87) * out + std::sin(0.87) * Eigen::Vector3d::UnitZ());
    const Eigen::Matrix3d R = uprightLookRotation((kin.p_W_visual_target - p).normalized());
    for (int samples : {1, 4}) {
      camera::SceneRenderer renderer(pair, scene, {w, h, samples});
      gl_renderer = renderer.glRenderer();
      const camera::MarkerVisibility detector(camera::markerParamsOf(pair, 10.0), renderer.intrinsics());
      cv::Mat image;
      renderer.render(kin, p, R, false, image);  // warm up (shader compilation, first allocation)
      auto t0 = SteadyClock::now();
      for (long i = 0; i < frames; ++i) renderer.render(kin, p, R, false, image);
      const double render_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();
      bool seen = detector.observe(image).visible;
      t0 = SteadyClock::now();
      for (long i = 0; i < frames; ++i) seen = detector.observe(image).visible && seen;
      const double detect_s = std::chrono::duration<double>(SteadyClock::now() - t0).count();
      char label[64];
      std::snprintf(label, sizeof label, "%dx%d, %d sample%s%s", w, h, samples, samples > 1 ? "s" : "",
                    seen ? "" : " (marker NOT seen)");
      std::printf("  %-28s %14.1f %14.2f %11.1f\n", label, double(frames) / render_s,
                  1e3 * render_s / double(frames), double(frames) / detect_s);
    }
  }
  std::printf("  renderer: OpenGL 3.3 core through EGL, %s\n", gl_renderer.c_str());

  // 2. Over DDS, the shipped camera and visibility params (the marker backend).
  char tmpl[] = "/tmp/vpsc-bench-camera-XXXXXX";
  if (mkdtemp(tmpl) == nullptr) throw std::runtime_error("cannot create a log directory under /tmp");
  const std::string log_dir = tmpl;
  const std::string domain = std::to_string(150 + getpid() % 50);
  const std::string uri = "file://" + std::filesystem::absolute(params_dir + "/dds/loopback.xml").string();
  setenv("VPSC_DOMAIN_ID", domain.c_str(), 1);
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  const std::vector<std::string> env{"VPSC_DOMAIN_ID=" + domain, "CYCLONEDDS_URI=" + uri};
  const std::string nodes = std::filesystem::absolute(params_dir + "/nodes").string();
  {
    std::ifstream in(nodes + "/visibility.yaml");
    std::ofstream out(log_dir + "/visibility.yaml");
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("backend:", 0) == 0) line = "backend: marker";
      if (line.rfind("pair: ../", 0) == 0) line = "pair: " + nodes + "/" + line.substr(6);
      if (line.rfind("scene: ../", 0) == 0) line = "scene: " + nodes + "/" + line.substr(7);
      out << line << "\n";
    }
  }
  std::vector<node::ChildProcess> children;
  children.emplace_back(bin_dir + "/vpsc-robot-sim",
                        std::vector<std::string>{"--params", nodes + "/robot-sim.yaml"}, env,
                        log_dir + "/robot-sim.log");
  children.emplace_back(bin_dir + "/vpsc-camera-sim",
                        std::vector<std::string>{"--params", nodes + "/camera-sim.yaml"}, env,
                        log_dir + "/camera-sim.log");
  children.emplace_back(bin_dir + "/vpsc-visibility",
                        std::vector<std::string>{"--params", log_dir + "/visibility.yaml"}, env,
                        log_dir + "/visibility.log");
  dds::Participant participant;
  dds::Reader<vpsc_msgs_Image> images(participant, dds::topics::kCameraImage);
  dds::Reader<vpsc_msgs_Visibility> visibility(participant, dds::topics::kVisibility);
  dds::WaitSet ws(participant);
  ws.attach(images.condition());
  ws.attach(visibility.condition());
  std::fprintf(stderr,
               "starting robot-sim, camera-sim, visibility (marker) on DDS domain %s (logs in %s)...\n",
               domain.c_str(), log_dir.c_str());
  std::vector<double> image_ms, verdict_ms;
  uint32_t width = 0, height = 0;
  auto take = [&] {
    images.take([&](const vpsc_msgs_Image& img, const dds_sample_info_t&) {
      image_ms.push_back(nowMs(img.header.stamp));
      width = img.width, height = img.height;
    });
    visibility.take([&](const vpsc_msgs_Visibility& v, const dds_sample_info_t&) {
      if (std::string(v.source) == "aruco") verdict_ms.push_back(nowMs(v.header.stamp));
    });
  };
  const auto ready_by = SteadyClock::now() + std::chrono::seconds(60);
  while (width == 0 || verdict_ms.empty()) {  // warm up: images and a verdict arrive
    ws.waitUntil(SteadyClock::now() + std::chrono::milliseconds(100));
    take();
    for (node::ChildProcess& c : children) {
      if (!c.running()) throw std::runtime_error("a component exited at start; see " + c.logFile());
    }
    if (SteadyClock::now() > ready_by) throw std::runtime_error("no images within 60 s; logs in " + log_dir);
  }
  image_ms.clear();
  verdict_ms.clear();
  const auto end = SteadyClock::now() +
                   std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(seconds));
  while (SteadyClock::now() < end) {
    ws.waitUntil(end);
    take();
  }
  for (node::ChildProcess& c : children) c.stop();
  std::printf("\n  live, %ux%u bgr8 (%.2f MB per frame), %.0f s, loopback DDS domain %s\n", width, height,
              double(width) * height * 3 / 1e6, seconds, domain.c_str());
  std::printf("  %-52s %8s %9s %9s %9s\n", "ms", "samples", "median", "p99", "max");
  printRow("capture -> image received (render + DDS)", image_ms);
  printRow("capture -> marker verdict received (+ detection)", verdict_ms);
  std::printf("  images per second received: %.1f\n", double(image_ms.size()) / seconds);
  std::error_code ignored;
  std::filesystem::remove_all(log_dir, ignored);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  const cli::Command command = commandLine(options);
  try {
    if (!cli::parse(command, argc, argv)) return 0;
    if (options.bin_dir.empty()) options.bin_dir = std::filesystem::path(argv[0]).parent_path().string();
    return run(options);
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "vpsc-bench-camera: %s\n%s", e.what(), cli::help(command).c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vpsc-bench-camera: %s\n", e.what());
    return 1;
  }
}
