// DISTANCE (paper §V): the closer robot when both can access the next
// object, the only one when one can, a new plan when none can.
#include "planners/allocation/common.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

class DistanceAllocator final : public PlanFollowingAllocator {
 protected:
  std::optional<Task> choose(const AllocationState& state, int object, const std::vector<int>& robots,
                             bool&) override {
    if (robots.empty()) return std::nullopt;
    return Task{object, closest_robot(*state.clutter, robots, object)};
  }
};

}  // namespace

std::vector<ParameterSpec> distance_parameters() { return {}; }

std::unique_ptr<Allocator> make_distance(std::uint64_t, const ParameterValues&) { return std::make_unique<DistanceAllocator>(); }

}  // namespace duet
