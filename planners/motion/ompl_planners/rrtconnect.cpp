// RRTConnect (Kuffner & LaValle 2000), OMPL 1.5.2: two trees grown towards
// uniform samples and greedily connected.  The default planner; the paths
// are those of the first version of Duet (same seeds, same waypoints).
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include "planners/motion/ompl_planners/ompl_planner.hpp"
#include "planners/motion/planner_registry.hpp"

namespace duet {
namespace {

// Its own generator (OMPL seeds it from a process-wide sequence) reseeded
// from the query; OMPL 1.5.2's RRTConnect draws all its samples from the
// space's sampler, so this is a guard only.
class SeededRRTConnect final : public ompl::geometric::RRTConnect {
 public:
  SeededRRTConnect(const ompl::base::SpaceInformationPtr& si, std::uint64_t seed) : RRTConnect(si) {
    rng_.setLocalSeed(ompl_seed(seed));
  }
};

std::shared_ptr<ompl::base::Planner> build(const ompl::base::SpaceInformationPtr& si, std::uint64_t seed) {
  auto planner = std::make_shared<SeededRRTConnect>(si, seed);
  planner->setNearestNeighbors<ompl::NearestNeighborsLinear>();  // GNAT's pivots are random
  return planner;
}

}  // namespace

// OMPL's default range, 0.2 x the space's extent (2.6 rad for 7 DOF, 3.7 for
// 14), makes long extensions that mostly collide in the shelf.
std::vector<ParameterSpec> rrtconnect_parameters() {
  return ompl_planner_parameters(4000, {{"range", ParameterType::real, 1.0, 0.0, 100.0,
                                         "longest extension (rad, joint-space distance); 0: OMPL's default, "
                                         "0.2 x the space's extent"}});
}

std::unique_ptr<MotionPlanner> make_rrtconnect(const CollisionWorld& world, MotionPlannerOptions options) {
  return std::make_unique<OmplMotionPlanner>(world, std::move(options), build);
}

}  // namespace duet
