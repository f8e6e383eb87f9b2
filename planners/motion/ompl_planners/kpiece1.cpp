// KPIECE1 (Şucan & Kavraki 2008), OMPL 1.5.2: one tree, expanded from the
// cells of a grid on a projection of the joint space, exterior cells
// preferred.  The projection is the first two joints of each moving arm
// (2 dimensions for one arm, 4 for two): they carry the arm furthest, and
// OMPL's default for a real vector space is a random linear projection,
// drawn from OMPL's process-wide generator.  Cells are OMPL's default size
// for that projection (a 20th of each joint's range).
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>

#include "core/random.hpp"
#include "planners/motion/ompl_planners/ompl_planner.hpp"
#include "planners/motion/planner_registry.hpp"

namespace duet {
namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// KPIECE1's grid type, named where KPIECE1's protected Motion is visible.
struct KPIECE1Types : og::KPIECE1 {
  using Grid = og::Discretization<Motion>;
};

// OMPL 1.5.2's Discretization (KPIECE1's grid) chooses cells and motions
// with a private ompl::RNG that it seeds from OMPL's process-wide sequence
// and offers no way to reseed: its draws would depend on how many
// generators the process made before.  The names in an explicit
// instantiation are exempt from access checking ([temp.spec.general]/6), so
// this one instantiation hands out a pointer to that member; if OMPL renames
// it, this stops compiling.
struct GridRng {
  using type = ompl::RNG KPIECE1Types::Grid::*;
  friend type member_pointer(GridRng);
};
template <typename Tag, typename Tag::type pointer>
struct ExposeMember {
  friend typename Tag::type member_pointer(Tag) { return pointer; }
};
template struct ExposeMember<GridRng, &KPIECE1Types::Grid::rng_>;

// Both its generators, its own (goal bias) and its grid's (cell and motion
// choice), reseeded from the query.
class SeededKPIECE1 final : public og::KPIECE1 {
 public:
  SeededKPIECE1(const ob::SpaceInformationPtr& si, std::uint64_t seed) : KPIECE1(si) {
    rng_.setLocalSeed(ompl_seed(derive_seed(seed, 1)));
    (disc_.*member_pointer(GridRng{})).setLocalSeed(ompl_seed(derive_seed(seed, 2)));
  }
};

std::shared_ptr<ob::Planner> build(const ob::SpaceInformationPtr& si, std::uint64_t seed) {
  auto planner = std::make_shared<SeededKPIECE1>(si, seed);
  std::vector<unsigned> joints;
  for (unsigned first = 0; first < si->getStateDimension(); first += kJoints) joints.insert(joints.end(), {first, first + 1});
  planner->setProjectionEvaluator(
      std::make_shared<ob::RealVectorOrthogonalProjectionEvaluator>(si->getStateSpace(), joints));
  return planner;
}

}  // namespace

// OMPL's defaults but two.  The budget: one KPIECE1 iteration is one motion
// (an RRTConnect iteration is an extension and a connection, many).  The
// range: KPIECE1 samples its next state within `range` of every joint of
// the state it expands, and OMPL's default, 0.2 x the space's extent (2.6 rad
// for 7 DOF, 3.7 for 14), reaches across most of every joint's range.  Of
// 0.25, 0.5, 1 and 2 rad, 0.5 took the least time over the two-arm queries
// of the tests and of the benchmark together (16.5 s against 27.7, 22.1 and
// more; OMPL's default 2.6 times as long as 1 on the tests').
std::vector<ParameterSpec> kpiece1_parameters() {
  return ompl_planner_parameters(
      20000,
      {{"range", ParameterType::real, 0.5, 0.0, 100.0,
        "largest step of each joint from the expanded state (rad); 0: OMPL's default, 0.2 x the space's extent"},
       {"goal_bias", ParameterType::real, 0.05, 0.0, 1.0, "probability of expanding towards the goal"},
       {"border_fraction", ParameterType::real, 0.9, 0.0, 1.0, "least fraction of expansions from exterior cells"},
       {"failed_expansion_score_factor", ParameterType::real, 0.5, 1e-6, 1.0,
        "a cell's score is multiplied by this when an expansion from it fails"},
       {"min_valid_path_fraction", ParameterType::real, 0.2, 1e-6, 1.0,
        "a colliding extension keeps its valid part if at least this fraction"}});
}

std::unique_ptr<MotionPlanner> make_kpiece1(const CollisionWorld& world, MotionPlannerOptions options) {
  return std::make_unique<OmplMotionPlanner>(world, std::move(options), build);
}

}  // namespace duet
