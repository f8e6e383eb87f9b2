// The traversability graph (T-graph) and object rearrangement planning, ORP
// (paper §IV-A, DESIGN §5).
//
// Per robot i and state (removed set S, failure set F_i): nodes are the robot
// node R_i, every present object and the freed location of every removed
// object.  Two edge rules (scene tgraph.rule):
// - disc: an edge (a, b) is blocked iff a present object k not in {a, b} has
//   squared_distance(segment ab, c_k) < (r_k + r_g + m)^2, decided exactly.
// - hand: edges are directed, a -> b the hand moving from a into b.  A pick of
//   a present object b is blocked by the wrist and palm corridor up to the
//   stand-off s = c_b - L d/|d| (d = c_b - c_a; s = c_a when |d| <= L),
//   squared_distance(segment(c_a, s), c_k) < (r_k + h + m)^2, or by the
//   fingers, |c_k - c_b|^2 < (r_b + r_k + t_f + c)^2 and (c_k - c_b).d < 0;
//   a pass into a free or robot node by the corridor all the way to c_b.
//   Optional (TGraphParams palm_half_width p, wrist_length w; off when 0):
//   the palm's stretch, segment(c_b - kPalmFar u, c_b - kPalmNear u) with
//   u = d/|d|, blocked closer than r_k + p + m; and when |d| < w the corridor
//   continued straight back, segment(c_b - w u, c_a), with the corridor's
//   threshold.  Their end points are computed in IEEE double in one order too.
//
// Exactness of the hand rule: s is computed in IEEE double in one fixed order
// (standoff_point; no FMA contraction, -ffp-contract=off, and sqrt is
// correctly rounded), so every IEEE-754 machine gets the same s; from there
// on every test is an exact predicate on doubles (segment_blocked on (c_a, s),
// finger_blocked with CGAL's filtered exact predicates).  Thresholds are sums
// in IEEE double as written, left to right, then squared.
#pragma once

#include <optional>
#include <vector>

#include "core/geometry.hpp"
#include "core/instance.hpp"
#include "core/object_set.hpp"
#include "core/robots.hpp"
#include "core/scene.hpp"

namespace duet {

/// Where the Panda's hand body lies behind the tool centre point along the
/// approach (m): from the hand's base (kTcpZ behind it) to the front of its
/// body capsule (0.08 m in front of the base; docs/panda.md).
inline constexpr double kPalmFar = 0.1034;
inline constexpr double kPalmNear = 0.1034 - 0.08;

/// The exact blocking predicate: squared_distance(segment ab, c) < threshold2.
/// A double filter answers clear cases; CGAL's exact predicate the rest.
bool segment_blocked(Vec2 a, Vec2 b, Vec2 c, double threshold2);

/// The hand rule's stand-off point for the hand moving from a into the object
/// at b: b - standoff * d / |d| with d = b - a when |d| > standoff, else a.
/// IEEE double in this order: d = (b.x - a.x, b.y - a.y), |d| = sqrt(d.x * d.x
/// + d.y * d.y), s = (b.x - (standoff * d.x) / |d|, b.y - (standoff * d.y) / |d|).
Vec2 standoff_point(Vec2 a, Vec2 b, double standoff);

/// The hand rule's finger test, exactly: |c - b|^2 < threshold2 and
/// (c - b).(b - a) < 0 (c on the approach side of b, strictly).
bool finger_blocked(Vec2 a, Vec2 b, Vec2 c, double threshold2);

/// The clutter as the T-graph sees it: the rule and its parameters, object
/// centres and radii, their corridor thresholds (r_k + r_g + m)^2 (disc) or
/// (r_k + h + m)^2 (hand) computed in IEEE double, and the robot nodes.
class Clutter {
 public:
  Clutter(const Instance& instance, const Scene& scene);

  TGraphRule rule() const { return params_.rule; }
  int object_count() const { return static_cast<int>(centres_.size()); }
  int target() const { return target_; }
  Vec2 centre(int object) const { return centres_[static_cast<std::size_t>(object)]; }
  Vec2 robot_node(int robot) const { return robot_nodes_[robot]; }
  /// Where the hand may enter for robot `robot` (the scene's access model):
  /// the robot node alone, or its band's entry points (in band order).
  const std::vector<Vec2>& entries(int robot) const { return entries_[robot]; }
  /// The first entry point of the robot's (straightest in front of `toward`)
  /// from which the pick of present object b is free, or the pass into
  /// position b (b_object its object, -1 for none); nullopt if none is.
  std::optional<Vec2> entry_to_pick(int robot, int b_object, const ObjectSet& removed) const;
  std::optional<Vec2> entry_to_pass(int robot, Vec2 b, int b_object, const ObjectSet& removed) const;
  int robot_count() const { return robot_nodes_.size(); }

  /// Whether the edge from position a into present object b is free as a pick
  /// of b: of every present object other than a_object (-1 for a robot node)
  /// and b.  disc: the segment to c_b; hand: the corridor to the stand-off
  /// point and the fingers.
  bool pick_free(Vec2 a, int a_object, int b_object, const ObjectSet& removed) const;
  /// Whether the edge from position a into position b is free as a pass: the
  /// segment (disc) or the corridor (hand) all the way to b, of every present
  /// object other than the endpoints' own (ids -1 for none).  Symmetric in a, b.
  bool pass_free(Vec2 a, int a_object, Vec2 b, int b_object, const ObjectSet& removed) const;

  /// Access (DESIGN §5): robot can reach present object o through free nodes
  /// only (passes), the last edge a pick of o.
  bool can_access(int robot, int object, const ObjectSet& removed, const ObjectSet& failed) const;
  /// The node the end-effector comes from when it accesses o: the robot node
  /// or the freed location at the tail of the pick of o found by a
  /// fewest-hops search (breadth-first, object ids ascending); nullopt without
  /// access.  The grasp approaches along it.
  std::optional<Vec2> approach_from(int robot, int object, const ObjectSet& removed, const ObjectSet& failed) const;

 private:
  // The corridor test shared by the disc rule's edges and the hand rule's passes.
  bool corridor_free(Vec2 a, int a_object, Vec2 b, int b_object, const ObjectSet& removed) const;

  TGraphParams params_;
  std::vector<Vec2> centres_;
  std::vector<double> radii_;
  std::vector<double> heights_;
  std::vector<double> threshold2_;
  PerRobot<Vec2> robot_nodes_;
  PerRobot<std::vector<Vec2>> entries_;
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

/// One robot's T-graph in one state.  Node 0 is the robot node.  Edges are
/// directed (the disc rule's are symmetric): u -> v is the hand moving from
/// node u into node v, free as a pick (v a present object) and as a pass
/// (v's position reached by the full corridor; the disc rule does not tell
/// them apart).
class TGraph {
 public:
  TGraph(const Clutter& clutter, int robot, const ObjectSet& removed, const ObjectSet& failed);

  int robot() const { return robot_; }
  const std::vector<TGraphNode>& nodes() const { return nodes_; }
  /// The edge u -> v is free as v needs it: a pick when v is a present
  /// object, a pass when v is a free node or the robot node.
  bool adjacent(int u, int v) const {
    return (edges_[index(u, v)] & (nodes_[static_cast<std::size_t>(v)].kind == NodeKind::object ? kPick : kPass)) != 0;
  }
  /// u -> v is free as a pick of v (never when v is not a present object).
  bool pick_free(int u, int v) const { return (edges_[index(u, v)] & kPick) != 0; }
  /// u -> v is free as a pass through v's position (any kind of v).
  bool pass_free(int u, int v) const { return (edges_[index(u, v)] & kPass) != 0; }
  /// Node index of an object (present or freed), or -1.
  int node_of(int object) const;

  bool can_access(int object) const;
  /// The plan minimizing (present objects on the path, length), ties to the
  /// lexicographically smaller sequence of node ids; nullopt if none.  The
  /// edge into the target is a pick, into a free node a pass, into any other
  /// present object both (the hand later passes through its freed location).
  std::optional<Plan> plan(int target) const;

 private:
  static constexpr char kPick = 1, kPass = 2;
  std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(u) * nodes_.size() + static_cast<std::size_t>(v);
  }
  // Where an edge from or to the robot node (node 0) starts: its entry point.
  Vec2 entry(int v, bool pick) const { return (pick ? pick_entry_ : pass_entry_)[static_cast<std::size_t>(v)]; }
  int robot_;
  std::vector<TGraphNode> nodes_;
  std::vector<char> edges_;  // kPick | kPass per ordered pair (u, v)
  std::vector<Vec2> pick_entry_, pass_entry_;  // per node v: the entry point of 0 -> v
};

/// O_R^i for robot i in the given state (builds its T-graph).
std::optional<Plan> plan_for_robot(const Clutter& clutter, int robot, const ObjectSet& removed,
                                   const ObjectSet& failed);

}  // namespace duet
