#include "core/versions.hpp"

#include <CGAL/version.h>
#include <Eigen/Core>

#include <string>

namespace duet {

nlohmann::json core_library_versions() {
  const std::string eigen = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
                            "." + std::to_string(EIGEN_MINOR_VERSION);
  const std::string json_version = std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                   std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                   std::to_string(NLOHMANN_JSON_VERSION_PATCH);
  return {{"eigen", eigen}, {"cgal", CGAL_VERSION_STR}, {"nlohmann_json", json_version}};
}

}  // namespace duet
