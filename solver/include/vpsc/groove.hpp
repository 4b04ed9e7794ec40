// The Groove loss of RelaxedIK: a narrow Gaussian well around the target plus a wide polynomial bowl,
//   groove(x) = -exp(-(x - t)^d / (2 c^2)) + f (x - t)^g,
// with integer exponents d and g (so that negative x - t is well defined). Value -1 + f*0 at x = t.
#pragma once

#include <cmath>

namespace vpsc {

struct GrooveParams {
  double t = 0.0;   ///< target value of the term
  int d = 2;        ///< Gaussian exponent (positive, even for a two-sided well)
  double c = 0.1;   ///< Gaussian width
  double f = 10.0;  ///< polynomial weight
  int g = 2;        ///< polynomial exponent (positive)
};

inline double integerPower(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; ++i) r *= x;
  return r;
}

/// Loss value; if `derivative` is non-null also d(groove)/dx. Uses the general g f (x - t)^(g - 1), not the
/// g = 2 special case an earlier public implementation hard-coded.
inline double groove(double x, const GrooveParams& p, double* derivative) {
  const double u = x - p.t;
  const double two_c2 = 2.0 * p.c * p.c;
  const double ud1 = integerPower(u, p.d - 1);
  const double ug1 = integerPower(u, p.g - 1);
  const double gauss = std::exp(-(ud1 * u) / two_c2);
  if (derivative) *derivative = gauss * p.d * ud1 / two_c2 + p.g * p.f * ug1;
  return -gauss + p.f * ug1 * u;
}

}  // namespace vpsc
