// The simulated arm camera: the view from a pinhole camera of the scene's objects, both arms' collision
// capsules and the ArUco markers on the manipulator's end effector, rendered headless with OpenGL 3.3 core
// through EGL on Mesa (llvmpipe, the software rasterizer, when there is no GPU). DDS-free: vpsc-camera-sim,
// the tests and the benchmarks use it directly.
//
// The projection is the robot pair's pinhole model exactly (focal length from the diagonal field of view,
// principal point at the image centre, OpenCV's convention that pixel centres are at integer coordinates), so
// a point the ray-casting visibility projects to pixel (u, v) is drawn at (u, v), and the marker detector's
// pose estimate uses the same camera matrix.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "vpsc/dual_arm.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"

namespace vpsc::camera {

struct RenderOptions {
  int width_px = 640;  ///< the pair's image size or a scaled one (same aspect ratio)
  int height_px = 360;
  int samples = 4;       ///< multisample anti-aliasing (1: none); [1, 8]
  double near_m = 0.01;  ///< clip planes of the depth buffer
  double far_m = 20.0;
};

/// Throws RenderError when no OpenGL context can be made (no EGL, no Mesa driver) or a shader fails.
struct RenderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class SceneRenderer {
 public:
  /// Keeps references to pair and scene (must outlive the renderer). Makes its own EGL context, which
  /// render() makes current on the calling thread: one thread at a time per renderer. Throws ConfigError for
  /// bad options or a marker dictionary OpenCV does not know, RenderError when OpenGL is unavailable.
  SceneRenderer(const RobotPair& pair, const Scene& scene, const RenderOptions& options);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  /// The arm camera's view at kin's configuration (kin.p_W_camera, kin.R_W_camera), both arms drawn.
  /// image: CV_8UC3 BGR, reused if it already has the right size.
  void renderArmCamera(const DualArmKinematics& kin, cv::Mat& image);
  /// The view from a free camera (optical frame: x right, y down, z forward) with both arms at kin's
  /// configuration; the camera arm is drawn only if include_camera_arm.
  void render(const DualArmKinematics& kin, const Eigen::Vector3d& p_W_camera,
              const Eigen::Matrix3d& R_W_camera, bool include_camera_arm, cv::Mat& image);

  /// The intrinsics the image follows: the pair's scaled to the options' size.
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  /// "llvmpipe (LLVM 15.0.6, 256 bits)" or the GPU's name.
  const std::string& glRenderer() const { return gl_renderer_; }

 private:
  struct Gl;
  std::unique_ptr<Gl> gl_;
  const RobotPair& pair_;
  const Scene& scene_;
  RenderOptions options_;
  CameraIntrinsics intrinsics_;
  std::string gl_renderer_;
};

}  // namespace vpsc::camera
