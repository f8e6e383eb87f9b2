// duet params: every allocation method's and motion planner's declared
// parameters (name, type, default, range, description), for --param.
#include <cstdio>
#include <string>

#include "experiments/cli/command.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/motion/planner_registry.hpp"

namespace duet {
namespace {

void print(const std::string& what, const std::string& name, const ParameterValues& values) {
  std::printf("%s %s:%s\n", what.c_str(), name.c_str(), values.specs().empty() ? " (no parameters)" : "");
  for (const ParameterSpec& p : values.specs())
    std::printf("  --param %s.%s=%s  (%s in [%s, %s]) %s\n", name.c_str(), p.name.c_str(), values.text(p.name).c_str(),
                parameter_type_name(p.type), default_text(p.min).c_str(), default_text(p.max).c_str(), p.description.c_str());
}

}  // namespace

CommandAction declare_params(CLI::App&) {
  return [] {
    for (const AllocatorInfo& info : allocator_registry()) print("method", info.name, allocator_parameters(info));
    for (const PlannerInfo& info : planner_registry()) print("motion planner", info.name, planner_parameters(info));
    return 0;
  };
}

}  // namespace duet
