#include "marker_visibility.hpp"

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

MarkerVisibility::MarkerVisibility(const MarkerParams& params, const CameraIntrinsics& intrinsics)
    : params_(params), intrinsics_(intrinsics), dictionary_(dictionaryId(params.dictionary)) {
  if (!(params.side_m > 0.0)) throw ConfigError("marker side_m must be > 0");
  if (params.id < 0) throw ConfigError("marker id must be >= 0");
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
  cv::aruco::detectMarkers(gray, dict, corners, ids, cv::aruco::DetectorParameters::create(), rejected);
  MarkerObservation o;
  size_t k = ids.size();
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] == params_.id) k = i;
  }
  if (k == ids.size()) {
    o.reason =
        ids.empty() ? "not detected" : "not detected (other markers: " + std::to_string(ids.size()) + ")";
    return o;
  }
  double side = 0.0;
  for (int c = 0; c < 4; ++c) {
    o.corners_px[c] = Eigen::Vector2d(corners[k][c].x, corners[k][c].y);
    o.centre_px += 0.25 * o.corners_px[c];
  }
  for (int c = 0; c < 4; ++c) side += 0.25 * (o.corners_px[(c + 1) % 4] - o.corners_px[c]).norm();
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
