// Helpers shared by the unit tests: file locations and central differences.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

namespace vpsc::test {

inline std::string paramsPath(const std::string& relative) {
  return std::string(VPSC_PARAMS_DIR) + "/" + relative;
}
inline std::string dataPath(const std::string& relative) {
  return std::string(VPSC_TEST_DATA_DIR) + "/" + relative;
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
