// Helpers shared by the unit tests: file locations, central differences and seeded random rotations.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <random>
#include <string>

namespace vpsc::test {

inline std::string paramsPath(const std::string& relative) {
  return std::string(VPSC_PARAMS_DIR) + "/" + relative;
}
inline std::string dataPath(const std::string& relative) {
  return std::string(VPSC_TEST_DATA_DIR) + "/" + relative;
}

/// A rotation drawn uniformly (a normalised 4-D Gaussian is uniform on the unit quaternions) from the caller's
/// seeded generator. Tests draw from such generators only: Eigen's ::Random() reads the global rand(), whose
/// sequence depends on what else in the process called it.
inline Eigen::Quaterniond randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double w = n(rng), x = n(rng), y = n(rng), z = n(rng);  // declarators: drawn in this order
  return Eigen::Quaterniond(w, x, y, z).normalized();
}

/// Central-difference gradient of f at x with step h.
inline Eigen::VectorXd centralDifference(const std::function<double(const Eigen::VectorXd&)>& f,
                                         const Eigen::VectorXd& x, double h = 1e-6) {
  Eigen::VectorXd g(x.size());
  Eigen::VectorXd xp = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    xp[i] = x[i] + h;
    const double fp = f(xp);
    xp[i] = x[i] - h;
    const double fm = f(xp);
    xp[i] = x[i];
    g[i] = (fp - fm) / (2.0 * h);
  }
  return g;
}

}  // namespace vpsc::test
