// How the derived Foxglove channels (derived_channels.hpp) draw things: the clearance colour scale of the
// arms' capsules and the colours of the other entities, so that the docs, the tests and the layout agree.
#pragma once

#include <algorithm>
#include <cmath>

#include "foxglove_messages.hpp"

namespace vpsc::foxglove {

/// A capsule this far (m, surface to surface) from the other arm and the scene or farther is green: the
/// solver's arm-arm penalty margin (CollisionMargins::arm_arm_m), below which the collision term pushes back.
inline constexpr double kClearanceGreenM = 0.1;

/// The clearance colour: red at or below 0 m (contact), yellow at kClearanceGreenM / 2, green at
/// kClearanceGreenM or more, linear in between; alpha 0.6 (the URDF's own visuals show through). A
/// non-finite clearance (no pair of the capsule is checked) is grey.
inline Color clearanceColour(double clearance_m) {
  if (!std::isfinite(clearance_m)) return Color{0.6, 0.6, 0.6, 0.6};
  const double s = std::clamp(clearance_m / kClearanceGreenM, 0.0, 1.0);
  return s < 0.5 ? Color{1.0, 2.0 * s, 0.0, 0.6} : Color{2.0 * (1.0 - s), 1.0, 0.0, 0.6};
}

inline constexpr Color kSceneObjectColour{0.75, 0.7, 0.6, 0.8};  ///< a neutral cardboard grey
inline constexpr Color kRayClearColour{0.1, 0.9, 0.1, 1.0};
inline constexpr Color kRayBlockedColour{0.95, 0.1, 0.1, 1.0};
inline constexpr Color kRayOutOfViewColour{0.6, 0.6, 0.6, 1.0};  ///< outside the image: not cast
inline constexpr Color kFrustumColour{0.2, 0.6, 1.0, 1.0};
inline constexpr Color kTextColour{1.0, 1.0, 1.0, 1.0};

}  // namespace vpsc::foxglove
