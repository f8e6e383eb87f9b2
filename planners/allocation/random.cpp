// RANDOM (paper §V): as DISTANCE, but a uniform choice among the robots that
// can access the next object, drawn from the run's own stream.
#include "core/random.hpp"
#include "planners/allocation/common.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

class RandomAllocator final : public PlanFollowingAllocator {
 public:
  explicit RandomAllocator(std::uint64_t seed) : rng_(seed) {}

 protected:
  std::optional<Task> choose(const AllocationState&, int object, const std::vector<int>& robots,
                             bool&) override {
    if (robots.empty()) return std::nullopt;
    if (robots.size() == 1) return Task{object, robots.front()};
    return Task{object, robots[rng_.uniform_index(robots.size())]};
  }

 private:
  RandomStream rng_;
};

}  // namespace

std::vector<ParameterSpec> random_parameters() { return {}; }

std::unique_ptr<Allocator> make_random(std::uint64_t seed, const ParameterValues&) { return std::make_unique<RandomAllocator>(seed); }

}  // namespace duet
