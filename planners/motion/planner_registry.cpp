#include "planners/motion/planner_registry.hpp"

#include "planners/named_registry.hpp"

namespace duet {

// Every planner, the default first: name, label, description.  A new planner
// is one file in ompl_planners/ defining <name>_parameters() and
// make_<name>(const CollisionWorld&, MotionPlannerOptions), plus one X(...)
// line here, which also declares both.
#define DUET_MOTION_PLANNERS(X)                                                                              \
  X(rrtconnect, "RRTConnect", "bidirectional RRT, greedy connection (Kuffner & LaValle 2000); the default") \
  X(bitrrt, "BiTRRT", "bidirectional transition-based RRT (Devaurs, Siméon & Cortés 2013)")                \
  X(kpiece1, "KPIECE1", "interior-exterior cell exploration on a grid projection (Şucan & Kavraki 2008)")

#define DUET_DECLARE_PLANNER(name, label, description) \
  std::vector<ParameterSpec> name##_parameters();      \
  std::unique_ptr<MotionPlanner> make_##name(const CollisionWorld& world, MotionPlannerOptions options);
DUET_MOTION_PLANNERS(DUET_DECLARE_PLANNER)

const std::vector<PlannerInfo>& planner_registry() {
#define DUET_PLANNER_ENTRY(name, label, description) {{#name, label, description, name##_parameters()}, make_##name},
  static const std::vector<PlannerInfo> registry{DUET_MOTION_PLANNERS(DUET_PLANNER_ENTRY)};
  return registry;
}

const PlannerInfo* find_planner(std::string_view name) { return find_named(planner_registry(), name); }

std::string planner_names() { return joined_names(planner_registry()); }

ParameterValues planner_parameters(const PlannerInfo& info) { return ParameterValues(info.parameters); }

}  // namespace duet
