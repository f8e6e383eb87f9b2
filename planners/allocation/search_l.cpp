// SEARCH-L (beyond the paper): SEARCH with plan length first.  The cost is
// (tasks, tasks that do not switch), compared lexicographically, so that it
// never takes a longer plan to switch — the case where SEARCH's switches
// cost makespan (docs/beyond.md).  Same tree, same tie rules.
#include <utility>

#include "planners/allocation/allocation_tree.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

struct LengthThenSwitchCost {
  int tasks = 0;    // tasks on the path (objects relocated)
  int penalty = 0;  // of those, the ones that do not switch
  int robot = 0;    // the robot of the node's task (root and plan nodes: ℓ)
  std::pair<int, int> priority() const { return {tasks, penalty}; }
};

}  // namespace

std::vector<ParameterSpec> search_l_parameters() { return {node_limit_parameter()}; }

std::unique_ptr<Allocator> make_search_l(std::uint64_t, const ParameterValues& parameters) {
  return make_tree_search(
      [](const AllocationState& state) { return LengthThenSwitchCost{0, 0, state.last_robot}; },
      [](const LengthThenSwitchCost& parent, const TreePosition& at) {
        if (!at.task) return parent;
        return LengthThenSwitchCost{parent.tasks + 1, parent.penalty + (at.task->robot == parent.robot ? 1 : 0),
                                    at.task->robot};
      },
      parameters);
}

}  // namespace duet
