// The traversability graph (T-graph) and object rearrangement planning, ORP
// (paper §IV-A, DESIGN §5).
//
// Per robot i and state (removed set S, failure set F_i): nodes are the robot
// node R_i, every present object and the freed location of every removed
// object.  An edge (a, b) is blocked iff a present object k not in {a, b}
// has squared_distance(segment ab, c_k) < (r_k + r_g + m)^2, decided exactly.
#pragma once

#include <optional>
#include <vector>

#include "core/geometry.hpp"
#include "core/instance.hpp"
#include "core/object_set.hpp"
#include "core/robots.hpp"
#include "core/scene.hpp"

namespace duet {

/// The exact blocking predicate: squared_distance(segment ab, c) < threshold2.
/// A double filter answers clear cases; CGAL's exact predicate the rest.
bool segment_blocked(Vec2 a, Vec2 b, Vec2 c, double threshold2);

/// The clutter as the T-graph sees it: object centres, their blocking
/// thresholds (r_k + r_g + m)^2 computed in IEEE double, and the robot nodes.
class Clutter {
 public:
  Clutter(const Instance& instance, const Scene& scene);

  int object_count() const { return static_cast<int>(centres_.size()); }
  int target() const { return target_; }
  Vec2 centre(int object) const { return centres_[static_cast<std::size_t>(object)]; }
  Vec2 robot_node(int robot) const { return robot_nodes_[robot]; }
  int robot_count() const { return robot_nodes_.size(); }

  /// Whether the segment between positions a and b is free of every present
  /// object other than the endpoints' own (endpoint ids -1 for none).
  bool edge_free(Vec2 a, int a_object, Vec2 b, int b_object, const ObjectSet& removed) const;

  /// Access (DESIGN §5): robot can reach present object o through free nodes only.
  bool can_access(int robot, int object, const ObjectSet& removed, const ObjectSet& failed) const;
  /// The node the end-effector comes from when it accesses o: the robot node
  /// or the freed location last on a fewest-hops path (breadth-first, object
  /// ids ascending); nullopt without access.  The grasp approaches along it.
  std::optional<Vec2> approach_from(int robot, int object, const ObjectSet& removed, const ObjectSet& failed) const;

 private:
  std::vector<Vec2> centres_;
  std::vector<double> threshold2_;
  PerRobot<Vec2> robot_nodes_;
  int target_ = 0;
};

enum class NodeKind { robot, object, free };

struct TGraphNode {
  NodeKind kind = NodeKind::robot;
  int object = -1;  // the object id (present or freed); -1 for the robot node
  Vec2 position;
};

/// A relocation plan O_R^i: the present objects on the chosen path, target last.
struct Plan {
  int robot = 0;
  std::vector<int> objects;
  double length = 0.0;  // Euclidean length of the path from R_i to the target
  friend bool operator==(const Plan&, const Plan&) = default;
};

/// One robot's T-graph in one state.  Node 0 is the robot node.
class TGraph {
 public:
  TGraph(const Clutter& clutter, int robot, const ObjectSet& removed, const ObjectSet& failed);

  int robot() const { return robot_; }
  const std::vector<TGraphNode>& nodes() const { return nodes_; }
  bool adjacent(int u, int v) const { return adjacency_[index(u, v)] != 0; }
  /// Node index of an object (present or freed), or -1.
  int node_of(int object) const;

  bool can_access(int object) const;
  /// The plan minimizing (present objects on the path, length), ties to the
  /// lexicographically smaller sequence of node ids; nullopt if none.
  std::optional<Plan> plan(int target) const;

 private:
  std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(u) * nodes_.size() + static_cast<std::size_t>(v);
  }
  int robot_;
  std::vector<TGraphNode> nodes_;
  std::vector<char> adjacency_;
};

/// O_R^i for robot i in the given state (builds its T-graph).
std::optional<Plan> plan_for_robot(const Clutter& clutter, int robot, const ObjectSet& removed,
                                   const ObjectSet& failed);

}  // namespace duet
