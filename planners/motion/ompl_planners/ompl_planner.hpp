// The set-up every OMPL planner shares (DESIGN §8), written once: the joint
// space of the moving robots with its bounds shrunk by
// panda::kPlanningLimitMargin, our seeded sampler, the query's validity
// checker and a motion validator bounded by robot displacement, the direct
// motion tried first, the iteration budget with a wall-clock safety net, and
// greedy shortcutting, and the declared parameters set by name.  A planner
// says only how to build its ompl::base::Planner and which parameters it
// declares (one file per planner in this folder).  Only forward
// declarations of OMPL here.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "planners/motion/motion_planner.hpp"
#include "planners/parameters.hpp"

namespace ompl::base {
class Planner;
class SpaceInformation;
}  // namespace ompl::base

namespace duet {

/// Builds a planner on `si`, its nearest-neighbour structure and projection
/// chosen, every random generator of its own (OMPL's ompl::RNG members)
/// seeded from `seed`; states are sampled by si's sampler, seeded from the
/// query.  The planner's declared parameters are then set by name through
/// its OMPL ParamSet (see ompl_planner_parameters()).
using OmplPlannerBuilder = std::shared_ptr<ompl::base::Planner> (*)(
    const std::shared_ptr<ompl::base::SpaceInformation>& si, std::uint64_t seed);

class OmplMotionPlanner final : public MotionPlanner {
 public:
  OmplMotionPlanner(const CollisionWorld& world, MotionPlannerOptions options, OmplPlannerBuilder build);
  MotionResult plan(const MotionQuery& query) const override;

 private:
  OmplPlannerBuilder build_;
};

/// The parameters of an OMPL planner, in this order: max_iterations (the
/// deterministic budget: calls of the termination condition, about one per
/// planner iteration) with its default, the planner's own,
/// shortcut_attempts and partial_shortcuts (the shared shortcutting) and time_limit_s (the
/// wall-clock safety net per query).  The planner's own carry the
/// names of its OMPL ParamSet ("range", "goal_bias", ...), which sets them.
std::vector<ParameterSpec> ompl_planner_parameters(int max_iterations, std::vector<ParameterSpec> own);

/// An ompl::RNG seed from one of ours: the low 32 bits, as std::mt19937 uses.
std::uint_fast32_t ompl_seed(std::uint64_t seed);

}  // namespace duet
