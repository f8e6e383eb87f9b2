// SEARCH (paper §IV-B1, DESIGN §6): uniform-cost search over allocations.
//
// The root has one child per robot plan O_R^i (robot order).  A node that has
// done k tasks of its plan has one child per robot that can access the plan's
// next object (robot order), with that object removed.  A child costs one
// more than its parent iff it is the second or later task overall and its
// robot is its parent's (no switch).  The frontier is ordered by cost, then
// generation order (FIFO); the goal test is applied when a node is chosen.
// Parameter node_limit: a memory guard, far beyond the paper's sizes.
#include <algorithm>
#include <queue>

#include "planners/allocation/common.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {
namespace {

class SearchAllocator final : public Allocator {
 public:
  explicit SearchAllocator(std::size_t node_limit) : node_limit_(node_limit) {}
  Decision decide(const AllocationState& state) override;

 private:
  struct Node {
    int parent = -1;
    int plan = -1;      // index into plans; -1 for the root
    int done = 0;       // tasks of the plan done along the path
    int robot = 0;      // robot of this node's task (plan nodes: ℓ)
    int object = -1;    // object of this node's task (-1: root or plan node)
    int cost = 0;       // g(n)
    ObjectSet removed;
  };
  std::size_t node_limit_;
};

Decision SearchAllocator::decide(const AllocationState& state) {
  Decision decision;
  const Clutter& clutter = *state.clutter;
  const std::vector<Plan> plans = robot_plans(state);
  if (plans.empty()) return decision;

  std::vector<Node> nodes;
  nodes.reserve(64);
  using Entry = std::pair<int, int>;  // (cost, generation index); generation index = node index
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> frontier;
  nodes.push_back(Node{-1, -1, 0, state.last_robot, -1, 0, state.removed});
  frontier.push({0, 0});
  while (!frontier.empty()) {
    const int index = frontier.top().second;
    frontier.pop();
    const Node node = nodes[static_cast<std::size_t>(index)];
    if (node.removed.contains(clutter.target())) {  // goal: the target is relocated
      for (int n = index; nodes[static_cast<std::size_t>(n)].object >= 0; n = nodes[static_cast<std::size_t>(n)].parent)
        decision.tasks.push_back(Task{nodes[static_cast<std::size_t>(n)].object, nodes[static_cast<std::size_t>(n)].robot});
      std::reverse(decision.tasks.begin(), decision.tasks.end());
      return decision;
    }
    if (nodes.size() + 2 * static_cast<std::size_t>(state.robot_count()) > node_limit_) {
      decision.failure = RunFailure{Failure::search_limit, ""};
      return decision;
    }
    auto add = [&](Node child) {
      nodes.push_back(std::move(child));
      frontier.push({nodes.back().cost, static_cast<int>(nodes.size() - 1)});
    };
    if (node.plan < 0) {  // the root: one child per plan
      for (std::size_t p = 0; p < plans.size(); ++p)
        add(Node{index, static_cast<int>(p), 0, state.last_robot, -1, 0, state.removed});
      continue;
    }
    const Plan& plan = plans[static_cast<std::size_t>(node.plan)];
    if (node.done >= static_cast<int>(plan.objects.size())) continue;
    const int object = plan.objects[static_cast<std::size_t>(node.done)];
    for (int j = 1; j <= state.robot_count(); ++j) {
      if (!clutter.can_access(j, object, node.removed, state.failed_of(j))) continue;
      Node child{index, node.plan, node.done + 1, j, object, node.cost, node.removed};
      // No switch costs one; the first task overall has no parent robot (ℓ = 0).
      if (j == node.robot) ++child.cost;
      child.removed.insert(object);
      add(std::move(child));
    }
  }
  return decision;  // no allocation reaches the target
}

}  // namespace

std::vector<ParameterSpec> search_parameters() {
  return {{"node_limit", ParameterType::integer, 4'000'000, 1, 100'000'000,
           "memory guard: the search fails with 'search limit' beyond this many nodes"}};
}

std::unique_ptr<Allocator> make_search(std::uint64_t, const ParameterValues& parameters) {
  return std::make_unique<SearchAllocator>(static_cast<std::size_t>(parameters.integer("node_limit")));
}

}  // namespace duet
