// The tree that SEARCH searches (paper §IV-B1, DESIGN §6), for every method
// that searches it with its own cost: SEARCH (switches), SEARCH-L (plan
// length, then switches) and MAKESPAN (the MMAS makespan of a duration model).
//
// The root has one child per robot plan O_R^i (robot order).  A node that
// has done k tasks of its plan has one child per robot that can access the
// plan's next object (robot order), with that object removed.  The frontier
// is ordered by the label's priority, then generation order (FIFO); the goal
// test is applied when a node is chosen: the target is removed.  With a
// priority that never decreases from parent to child (uniform cost, or A*
// with an admissible and consistent heuristic) the first goal chosen is a
// best one.
#pragma once

#include <algorithm>
#include <cstddef>
#include <memory>
#include <queue>
#include <utility>
#include <vector>

#include "planners/allocation/common.hpp"
#include "planners/parameters.hpp"

namespace duet {

/// Where a node stands in the tree: its plan (nullptr at the root), the
/// plan's tasks done along the path, and its task (nullptr for the root and
/// the plan nodes).
struct TreePosition {
  const Plan* plan = nullptr;
  int done = 0;
  const Task* task = nullptr;
};

/// Best-first search of the allocation tree.  `Label` is what a method keeps
/// per node, with `priority()` (anything ordered by <: lower is chosen
/// first); `extend(parent_label, position)` gives a child's label.  Fails
/// with Failure::search_limit beyond `node_limit` nodes.
template <class Label, class Extend>
Decision search_allocation_tree(const AllocationState& state, Label root, Extend&& extend, std::size_t node_limit) {
  Decision decision;
  const Clutter& clutter = *state.clutter;
  const std::vector<Plan> plans = robot_plans(state);
  if (plans.empty()) return decision;

  struct Node {
    int parent = -1;
    int plan = -1;  // index into plans; -1 for the root
    int done = 0;
    Task task{-1, 0};  // object -1: root or plan node
    ObjectSet removed;
    Label label;
  };
  std::vector<Node> nodes;
  nodes.reserve(64);
  const auto later = [&nodes](int a, int b) {  // the frontier's order, reversed for std::priority_queue
    const auto pa = nodes[static_cast<std::size_t>(a)].label.priority();
    const auto pb = nodes[static_cast<std::size_t>(b)].label.priority();
    if (pb < pa) return true;
    if (pa < pb) return false;
    return a > b;
  };
  std::priority_queue<int, std::vector<int>, decltype(later)> frontier(later);
  nodes.push_back(Node{-1, -1, 0, Task{-1, 0}, state.removed, std::move(root)});
  frontier.push(0);
  while (!frontier.empty()) {
    const int index = frontier.top();
    frontier.pop();
    const Node node = nodes[static_cast<std::size_t>(index)];
    if (node.removed.contains(clutter.target())) {  // goal: the target is relocated
      for (int n = index; nodes[static_cast<std::size_t>(n)].task.object >= 0; n = nodes[static_cast<std::size_t>(n)].parent)
        decision.tasks.push_back(nodes[static_cast<std::size_t>(n)].task);
      std::reverse(decision.tasks.begin(), decision.tasks.end());
      return decision;
    }
    if (nodes.size() + 2 * static_cast<std::size_t>(state.robot_count()) > node_limit) {
      decision.failure = RunFailure{Failure::search_limit, ""};
      return decision;
    }
    const auto add = [&](Node child) {
      nodes.push_back(std::move(child));
      frontier.push(static_cast<int>(nodes.size() - 1));
    };
    if (node.plan < 0) {  // the root: one child per plan
      for (std::size_t p = 0; p < plans.size(); ++p)
        add(Node{index, static_cast<int>(p), 0, Task{-1, 0}, state.removed, extend(node.label, TreePosition{&plans[p], 0, nullptr})});
      continue;
    }
    const Plan& plan = plans[static_cast<std::size_t>(node.plan)];
    if (node.done >= static_cast<int>(plan.objects.size())) continue;
    const int object = plan.objects[static_cast<std::size_t>(node.done)];
    for (int j = 1; j <= state.robot_count(); ++j) {
      if (!clutter.can_access(j, object, node.removed, state.failed_of(j))) continue;
      const Task task{object, j};
      Node child{index, node.plan, node.done + 1, task, node.removed, extend(node.label, TreePosition{&plan, node.done + 1, &task})};
      child.removed.insert(object);
      add(std::move(child));
    }
  }
  return decision;  // no allocation reaches the target
}

/// node_limit, the parameter of every tree search: a memory guard, far
/// beyond the paper's sizes.
inline ParameterSpec node_limit_parameter() {
  return {"node_limit", ParameterType::integer, 4'000'000, 1, 100'000'000,
          "memory guard: the search fails with 'search limit' beyond this many nodes"};
}

/// A method that is a tree search and nothing else: `root(state)` gives the
/// root's label, `extend` as above, node_limit from `parameters`.
template <class Root, class Extend>
std::unique_ptr<Allocator> make_tree_search(Root root, Extend extend, const ParameterValues& parameters) {
  class TreeSearch final : public Allocator {
   public:
    TreeSearch(Root r, Extend e, std::size_t limit) : root_(r), extend_(e), limit_(limit) {}
    Decision decide(const AllocationState& state) override {
      return search_allocation_tree(state, root_(state), extend_, limit_);
    }

   private:
    Root root_;
    Extend extend_;
    std::size_t limit_;
  };
  return std::make_unique<TreeSearch>(root, extend, static_cast<std::size_t>(parameters.integer("node_limit")));
}

}  // namespace duet
