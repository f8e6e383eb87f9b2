#include "planners/versions.hpp"

#include <ceres/version.h>
#include <fcl/config.h>
#include <ompl/config.h>

#include <string>

namespace duet {

nlohmann::json planner_library_versions() {
  // Debian's OMPL 1.5.2 defines OMPL_VERSION as "": the numbered macros are reliable.
  const std::string ompl = std::to_string(OMPL_MAJOR_VERSION) + "." + std::to_string(OMPL_MINOR_VERSION) + "." +
                           std::to_string(OMPL_PATCH_VERSION);
  return {{"ompl", ompl}, {"fcl", FCL_VERSION}, {"ceres", CERES_VERSION_STRING}};
}

}  // namespace duet
