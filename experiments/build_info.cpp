#include "experiments/build_info.hpp"

#include <CLI/Version.hpp>
#include <unistd.h>

#include <ctime>
#include <string>

#include "core/versions.hpp"
#include "planners/versions.hpp"
#include "duet_commit.hpp"  // generated at build time: DUET_GIT_COMMIT
#ifndef DUET_VERSION
#define DUET_VERSION "unknown"
#endif

namespace duet {

nlohmann::json build_info() {
  nlohmann::json libraries = core_library_versions();
  libraries.update(planner_library_versions());
  libraries["cli11"] = CLI11_VERSION;
  return {{"duet", DUET_VERSION},
          {"commit", DUET_GIT_COMMIT},
          {"compiler", std::string("g++ ") + __VERSION__},
          {"libraries", libraries}};
}

nlohmann::json host_info() {
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return {{"host", host}, {"date", date}};
}

}  // namespace duet
