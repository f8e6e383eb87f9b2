// BiTRRT (Devaurs, Siméon & Cortés 2013), OMPL 1.5.2: bidirectional
// transition-based RRT.  Without a cost map (our objective is OMPL's
// default, mechanical work with no state cost) its transition test accepts
// every motion, and it behaves as an RRTConnect whose connections advance
// one range at a time and whose refinement (short extensions) is rationed
// by frontier_node_ratio.
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>

#include "planners/motion/ompl_planners/ompl_planner.hpp"
#include "planners/motion/planner_registry.hpp"

namespace duet {
namespace {

// OMPL 1.5.2's BiTRRT has no generator of its own: it samples from the
// space's sampler, and its transition test is deterministic.
std::shared_ptr<ompl::base::Planner> build(const ompl::base::SpaceInformationPtr& si, std::uint64_t) {
  auto planner = std::make_shared<ompl::geometric::BiTRRT>(si);
  planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();  // GNAT's pivots are random
  return planner;
}

}  // namespace

// OMPL's defaults.  Its range is short already (0.2 x 0.175 x the space's
// extent: 0.46 rad for 7 DOF, 0.64 for 14): on the benchmark's two-arm
// queries 2.5 s in all, against 1.8 s at 0.5 rad, 3.4 s at 1 and 3.7 s at 2.
// Without a cost map the temperature parameters have no effect (see above);
// they are declared for completeness.  cost_threshold (default infinity) is
// not: every motion cost is far below it.
std::vector<ParameterSpec> bitrrt_parameters() {
  return ompl_planner_parameters(
      4000, {{"range", ParameterType::real, 0.0, 0.0, 100.0,
              "longest extension (rad, joint-space distance); 0: OMPL's default, 0.035 x the space's extent"},
             {"temp_change_factor", ParameterType::real, 0.1, 0.0, 1.0,
              "how much the temperature rises after a failed transition test (exp of this factor)"},
             {"init_temperature", ParameterType::real, 100.0, 1e-9, 1e9, "initial temperature of the transition test"},
             {"frontier_threshold", ParameterType::real, 0.0, 0.0, 100.0,
              "extensions shorter than this (rad) are refinement; 0: OMPL's default, 0.01 x the space's extent"},
             {"frontier_node_ratio", ParameterType::real, 0.1, 0.0, 1.0,
              "most refinement (non-frontier) nodes per frontier node"}});
}

std::unique_ptr<MotionPlanner> make_bitrrt(const CollisionWorld& world, MotionPlannerOptions options) {
  return std::make_unique<OmplMotionPlanner>(world, std::move(options), build);
}

}  // namespace duet
