#include "trajectory.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "vpsc/errors.hpp"

namespace vpsc::bench {

std::vector<TimedGoal> scriptedSweep(const Eigen::Vector3d& p0_W, const Eigen::Quaterniond& q0_W,
                                     double duration_s, double rate_hz, double slowdown) {
  std::vector<TimedGoal> out;
  const int n = static_cast<int>(std::lround(duration_s * rate_hz));
  for (int k = 0; k < n; ++k) {
    const double t = k / rate_hz;
    // Smooth ramp-in so the first second does not ask for an infinite acceleration.
    const double s = t < 1.0 ? 0.5 - 0.5 * std::cos(M_PI * t) : 1.0;
    const double w = 2.0 * M_PI / (10.0 * slowdown);
    const Eigen::Vector3d offset(0.15 * std::sin(w * t), -0.15 * std::sin(1.5 * w * t),
                                 0.08 * std::sin(2.0 * w * t));
    const Eigen::AngleAxisd tilt_x(0.2 * s * std::sin(w * t), Eigen::Vector3d::UnitX());
    const Eigen::AngleAxisd tilt_y(0.2 * s * std::sin(0.5 * w * t), Eigen::Vector3d::UnitY());
    out.push_back(TimedGoal{t, p0_W + s * offset, (tilt_x * tilt_y * q0_W).normalized()});
  }
  return out;
}

std::vector<TimedGoal> readGoalsCsv(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw ConfigError(path + ": cannot open goals file");
  std::vector<TimedGoal> out;
  std::string line;
  int line_no = 0;
  bool first_content_line = true;
  while (std::getline(file, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    const bool may_be_header = first_content_line;
    first_content_line = false;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    bool numeric = true;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double x = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || (*end != '\0' && *end != '\r' && *end != ' ')) numeric = false;
      v.push_back(x);
    }
    if (!numeric) {
      if (may_be_header) continue;  // a header line
      throw ConfigError(where + "expected numbers t,x,y,z,qx,qy,qz,qw, got '" + line + "'");
    }
    if (v.size() != 8) {
      throw ConfigError(where + "expected 8 columns t,x,y,z,qx,qy,qz,qw, got " + std::to_string(v.size()));
    }
    for (double x : v) {
      if (!std::isfinite(x)) throw ConfigError(where + "values must be finite");
    }
    TimedGoal g{v[0], Eigen::Vector3d(v[1], v[2], v[3]), Eigen::Quaterniond(v[7], v[4], v[5], v[6])};
    if (std::abs(g.orientation_W.norm() - 1.0) > 1e-3) {
      throw ConfigError(where + "quaternion (qx,qy,qz,qw) must have unit norm within 1e-3, got norm " +
                        std::to_string(g.orientation_W.norm()));
    }
    g.orientation_W.normalize();
    if (!out.empty() && g.t < out.back().t) {
      throw ConfigError(where + "t must not decrease (" + std::to_string(g.t) + " after " +
                        std::to_string(out.back().t) + ")");
    }
    out.push_back(g);
  }
  if (out.empty()) throw ConfigError(path + ": no goal rows");
  return out;
}

std::vector<TimedGoal> resample(const std::vector<TimedGoal>& goals, double rate_hz) {
  std::vector<TimedGoal> out;
  const double t0 = goals.front().t, t1 = goals.back().t;
  size_t i = 0;
  for (int k = 0;; ++k) {
    const double t = t0 + k / rate_hz;
    if (t > t1 + 1e-12) break;
    while (i + 1 < goals.size() && goals[i + 1].t <= t) ++i;
    if (i + 1 >= goals.size()) {
      out.push_back(TimedGoal{t - t0, goals.back().position_W, goals.back().orientation_W});
      continue;
    }
    const TimedGoal& a = goals[i];
    const TimedGoal& b = goals[i + 1];
    const double u = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
    out.push_back(TimedGoal{t - t0, (1 - u) * a.position_W + u * b.position_W,
                            a.orientation_W.slerp(u, b.orientation_W)});
  }
  return out;
}

}  // namespace vpsc::bench
