// Fuzz target: the strict YAML loaders of params files -- scene, robot pair, solver params, viewpoint params.
// The first byte picks the loader, the rest is the file. A bad file must be a ConfigError (naming file and
// key); anything else -- another exception, a crash, a sanitizer report -- is a finding.
#include "fuzz_support.hpp"
#include "vpsc/errors.hpp"
#include "vpsc/robot_pair.hpp"
#include "vpsc/scene.hpp"
#include "vpsc/solver_params.hpp"
#include "vpsc/viewpoint_arbiter.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path = vpsc::fuzz::writeInput(data + 1, size - 1, ".yaml");
  try {
    switch (data[0] % 4) {
      case 0: {
        const vpsc::Scene scene = vpsc::Scene::loadFile(path);
        // What the graph then asks of a scene: the pair's configurations, checked against its limits.
        static const vpsc::RobotPair pair =
            vpsc::RobotPair::loadFile(std::string(VPSC_PARAMS_DIR) + "/pairs/ur5_sawyer.yaml");
        try {
          scene.manipulatorConfiguration(pair);
          scene.cameraArmConfiguration(pair);
        } catch (const vpsc::ConfigError&) {
        }
        break;
      }
      case 1:
        vpsc::RobotPair::loadFile(path);
        break;
      case 2:
        vpsc::SolverParams::loadFile(path);
        break;
      case 3:
        vpsc::ViewpointParams::loadFile(path);
        break;
    }
  } catch (const vpsc::ConfigError&) {
  }
  return 0;
}
