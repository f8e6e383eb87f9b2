// SEARCH (paper §IV-B1, DESIGN §6): uniform-cost search over allocations
// (the tree of allocation_tree.hpp).  A child costs one more than its parent
// iff it is the second or later task overall and its robot is its parent's
// (no switch).
#include "planners/allocation/allocation_tree.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

struct SwitchCost {
  int cost = 0;   // g(n): tasks that do not switch
  int robot = 0;  // the robot of the node's task (root and plan nodes: ℓ, 0 before any task)
  int priority() const { return cost; }
};

}  // namespace

std::vector<ParameterSpec> search_parameters() { return {node_limit_parameter()}; }

std::unique_ptr<Allocator> make_search(std::uint64_t, const ParameterValues& parameters) {
  return make_tree_search([](const AllocationState& state) { return SwitchCost{0, state.last_robot}; },
                          [](const SwitchCost& parent, const TreePosition& at) {
                            if (!at.task) return parent;
                            // No switch costs one; the first task overall has no parent robot (ℓ = 0).
                            return SwitchCost{parent.cost + (at.task->robot == parent.robot ? 1 : 0), at.task->robot};
                          },
                          parameters);
}

}  // namespace duet
