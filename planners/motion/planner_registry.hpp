// The motion planners by name (DESIGN §8, §13), as the allocators': the
// command line, the results header and the tests read this table.  No OMPL
// here.  A new planner is one file in planners/motion/ompl_planners/
// defining
//   std::vector<ParameterSpec> <name>_parameters();   // its declared parameters
//   std::unique_ptr<MotionPlanner> make_<name>(const CollisionWorld&, MotionPlannerOptions);
// (for an OMPL planner: the shared set-up of ompl_planner.hpp plus how to
// build its ompl::base::Planner), plus one line in planner_registry.cpp,
// which declares both.  The build compiles every .cpp file in that folder.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "planners/motion/motion_planner.hpp"
#include "planners/named_registry.hpp"
#include "planners/parameters.hpp"

namespace duet {

/// `options.parameters` holds the planner's declared parameters.
using MotionPlannerFactory = std::unique_ptr<MotionPlanner> (*)(const CollisionWorld& world,
                                                                MotionPlannerOptions options);

struct PlannerInfo : NamedEntry {  // label as in OMPL
  MotionPlannerFactory create = nullptr;
};

/// Every registered planner, the default (rrtconnect) first.
const std::vector<PlannerInfo>& planner_registry();
/// A planner by name, or nullptr.
const PlannerInfo* find_planner(std::string_view name);
/// "rrtconnect, bitrrt, kpiece1": for error messages.
std::string planner_names();
/// The planner's declared parameters at their defaults.
ParameterValues planner_parameters(const PlannerInfo& info);

}  // namespace duet
