#include "marker_visibility.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "vpsc/errors.hpp"

namespace vpsc::camera {

namespace {

struct NamedDictionary {
  const char* name;
  int id;
};
const NamedDictionary kDictionaries[] = {
    {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
    {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
    {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
    {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
    {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
    {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
    {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
    {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
    {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
};

}  // namespace

int dictionaryId(const std::string& name) {
  std::string valid;
  for (const NamedDictionary& d : kDictionaries) {
    if (name == d.name) return d.id;
    valid += (valid.empty() ? "" : ", ") + std::string(d.name);
  }
  throw ConfigError("unknown ArUco dictionary '" + name + "'; valid: " + valid);
}

MarkerParams markerParamsOf(const RobotPair& pair, double min_side_px) {
  if (pair.markers.placements.empty()) {
    throw ConfigError(pair.file + ": manipulator.markers: the marker visibility needs the end effector's " +
                      "markers (dictionary, side, placements)");
  }
  MarkerParams params;
  params.dictionary = pair.markers.dictionary;
  try {
    dictionaryId(params.dictionary);
  } catch (const ConfigError& e) {
    throw ConfigError(pair.file + ": manipulator.markers.dictionary: " + e.what());
  }
  params.ids.clear();
  for (const MarkerPlacement& p : pair.markers.placements) params.ids.push_back(p.id);
  params.side_m = pair.markers.side_m;
  params.min_side_px = min_side_px;
  return params;
}

CameraIntrinsics intrinsicsForImage(const CameraIntrinsics& intrinsics, int width_px, int height_px,
                                    const std::string& what) {
  const double expected_height = double(width_px) * intrinsics.height_px / intrinsics.width_px;
  if (width_px < 16 || height_px < 16 || std::abs(expected_height - height_px) > 1.0) {
    std::ostringstream os;
    os << what << ": " << width_px << "x" << height_px << " is not the camera's " << intrinsics.width_px
       << "x" << intrinsics.height_px << " scaled (same aspect ratio within 1 px; for width " << width_px
       << " the height would be " << std::lround(expected_height) << ")";
    throw ConfigError(os.str());
  }
  CameraIntrinsics scaled = intrinsics;
  scaled.width_px = width_px;
  scaled.height_px = height_px;
  return scaled;
}

MarkerObservation withArmOcclusion(MarkerObservation marker, const VisibilityReport& arms,
                                   const std::string& arms_blocker) {
  if (!marker.visible || arms.visible) return marker;
  marker.visible = false;
  marker.reason = arms_blocker == "out of view" ? "marker seen, but the tool is partly out of view"
                                                : "marker seen, but the tool is hidden by " + arms_blocker;
  return marker;
}

MarkerVisibility::MarkerVisibility(const MarkerParams& params, const CameraIntrinsics& intrinsics)
    : params_(params), intrinsics_(intrinsics), dictionary_(dictionaryId(params.dictionary)) {
  if (!(params.side_m > 0.0)) throw ConfigError("marker side_m must be > 0");
  if (params.ids.empty()) throw ConfigError("marker ids: needs at least one");
  for (int id : params.ids) {
    if (id < 0) throw ConfigError("marker ids must be >= 0, got " + std::to_string(id));
  }
  const double f = intrinsics.focalLengthPx();
  K_ = cv::Matx33d(f, 0, 0.5 * intrinsics.width_px, 0, f, 0.5 * intrinsics.height_px, 0, 0, 1);
}

MarkerObservation MarkerVisibility::observe(const cv::Mat& image) const {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    throw std::invalid_argument("marker visibility: expected an 8-bit gray or BGR image");
  }
  if (image.cols != intrinsics_.width_px || image.rows != intrinsics_.height_px) {
    std::ostringstream os;
    os << "marker visibility: image is " << image.cols << "x" << image.rows << ", the camera's intrinsics "
       << intrinsics_.width_px << "x" << intrinsics_.height_px;
    throw std::invalid_argument(os.str());
  }
  cv::Mat gray;
  if (image.channels() == 3) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = image;
  }
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(dictionary_);
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners, rejected;
  // Sub-pixel corner refinement: without it the corners are the contour polygon's, about 1 px off at
  // 100 px markers, and the pose estimate inherits that.
  const cv::Ptr<cv::aruco::DetectorParameters> detector = cv::aruco::DetectorParameters::create();
  detector->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  cv::aruco::detectMarkers(gray, dict, corners, ids, detector, rejected);
  MarkerObservation o;
  // Of the end effector's markers detected, the largest in the image: the most reliable pose.
  size_t k = ids.size();
  double side = 0.0;
  for (size_t i = 0; i < ids.size(); ++i) {
    if (std::find(params_.ids.begin(), params_.ids.end(), ids[i]) == params_.ids.end()) continue;
    double s = 0.0;
    for (int c = 0; c < 4; ++c) s += 0.25 * cv::norm(corners[i][(c + 1) % 4] - corners[i][c]);
    if (k == ids.size() || s > side) {
      k = i;
      side = s;
    }
  }
  if (k == ids.size()) {
    o.reason =
        ids.empty() ? "not detected" : "not detected (other markers: " + std::to_string(ids.size()) + ")";
    return o;
  }
  o.id = ids[k];
  for (int c = 0; c < 4; ++c) {
    o.corners_px[c] = Eigen::Vector2d(corners[k][c].x, corners[k][c].y);
    o.centre_px += 0.25 * o.corners_px[c];
  }
  o.side_px = side;
  // The marker's own frame: centre at the origin, corners in OpenCV's order (top-left, clockwise), z out of
  // it.
  const double h = 0.5 * params_.side_m;
  const std::vector<cv::Point3d> object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  std::vector<cv::Point2d> image_points;
  for (const cv::Point2f& p : corners[k]) image_points.emplace_back(p.x, p.y);
  cv::Vec3d rvec, tvec;
  if (cv::solvePnP(object, image_points, K_, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE)) {
    o.pose_valid = true;
    o.p_C_marker = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
    cv::Matx33d R;
    cv::Rodrigues(rvec, R);
    Eigen::Matrix3d Re;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) Re(r, c) = R(r, c);
    o.q_C_marker = Eigen::Quaterniond(Re);
  }
  if (side < params_.min_side_px) {
    std::ostringstream os;
    os.precision(3);
    os << "too small: " << side << " px (min_side_px " << params_.min_side_px << ")";
    o.reason = os.str();
    return o;
  }
  o.visible = true;
  o.reason = "seen";
  return o;
}

}  // namespace vpsc::camera
