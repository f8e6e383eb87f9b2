#include "core/tgraph.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace duet {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

bool exact_blocked(Vec2 a, Vec2 b, Vec2 c, double threshold2) {
  const Kernel::Point_2 pa(a.x, a.y), pb(b.x, b.y), pc(c.x, c.y);
  const auto compare = Kernel().compare_squared_distance_2_object();
  if (pa == pb)  // a zero-length edge is its endpoint
    return compare(pa, pc, threshold2) == CGAL::SMALLER;
  return compare(Kernel::Segment_2(pa, pb), pc, threshold2) == CGAL::SMALLER;
}

}  // namespace

bool segment_blocked(Vec2 a, Vec2 b, Vec2 c, double threshold2) {
  // Clear case 1: c is far outside the segment's bounding box.
  const double reach = std::sqrt(threshold2) * (1.0 + 1e-9) + 1e-9;
  if (c.x < std::min(a.x, b.x) - reach || c.x > std::max(a.x, b.x) + reach ||
      c.y < std::min(a.y, b.y) - reach || c.y > std::max(a.y, b.y) + reach)
    return false;
  // Clear case 2: the double estimate is far from the threshold.  Its error is
  // a few ulps of |ab|^2 + |ac|^2; the guard band is ~10^6 times that.
  const double abx = b.x - a.x, aby = b.y - a.y, acx = c.x - a.x, acy = c.y - a.y;
  const double ab2 = abx * abx + aby * aby;
  const double ac2 = acx * acx + acy * acy;
  double t = ab2 > 0.0 ? (acx * abx + acy * aby) / ab2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double dx = acx - t * abx, dy = acy - t * aby;
  const double d2 = dx * dx + dy * dy;
  const double band = 1e-10 * (1.0 + ab2 + ac2 + threshold2);
  if (d2 > threshold2 + band) return false;
  if (d2 < threshold2 - band) return true;
  return exact_blocked(a, b, c, threshold2);
}

Vec2 standoff_point(Vec2 a, Vec2 b, double standoff) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double length = std::sqrt(dx * dx + dy * dy);
  if (!(length > standoff)) return a;
  return Vec2{b.x - standoff * dx / length, b.y - standoff * dy / length};
}

bool finger_blocked(Vec2 a, Vec2 b, Vec2 c, double threshold2) {
  // Clear case: c is far outside the disc's bounding box (as in segment_blocked).
  const double reach = std::sqrt(threshold2) * (1.0 + 1e-9) + 1e-9;
  if (std::abs(c.x - b.x) > reach || std::abs(c.y - b.y) > reach) return false;
  const Kernel::Point_2 pa(a.x, a.y), pb(b.x, b.y), pc(c.x, c.y);
  const Kernel kernel;
  // (c - b).(b - a) < 0  <=>  (a - b).(c - b) > 0: the angle at b is acute.
  return kernel.angle_2_object()(pa, pb, pc) == CGAL::ACUTE &&
         kernel.compare_squared_distance_2_object()(pc, pb, threshold2) == CGAL::SMALLER;
}

Clutter::Clutter(const Instance& instance, const Scene& scene)
    : params_(scene.tgraph), target_(instance.target) {
  // The corridor's half-width beyond r_k: r_g (disc) or h (hand).
  const double half = params_.rule == TGraphRule::hand ? params_.hand_half_width : params_.gripper_radius;
  for (const Object& o : instance.objects) {
    centres_.push_back(o.centre());
    radii_.push_back(o.r);
    heights_.push_back(o.h);
    // (r_k + r_g + m) or (r_k + h + m) in IEEE double as written, left to right (DESIGN §5).
    const double t = o.r + half + params_.margin;
    threshold2_.push_back(t * t);
  }
  for (const RobotSetup& r : scene.robots) {
    robot_nodes_.push_back(r.node);
    std::vector<Vec2> entries;
    if (!scene.access) {
      entries.push_back(r.node);
    } else {
      // lo + k * step while below hi, then hi: in IEEE double as written.
      const auto [lo, hi] = scene.access->bands[static_cast<std::size_t>(r.id - 1)];
      for (int k = 0; lo + k * scene.access->step < hi; ++k) entries.push_back(Vec2{lo + k * scene.access->step, r.node.y});
      entries.push_back(Vec2{hi, r.node.y});
    }
    entries_.push_back(std::move(entries));
  }
}

namespace {
// The entry points in the access model's order toward x: least |e.x - x|
// first, the lower x on ties (entries ascend in x).
template <typename Try>
std::optional<Vec2> first_entry(const std::vector<Vec2>& entries, double x, Try&& free) {
  std::size_t right = static_cast<std::size_t>(
      std::lower_bound(entries.begin(), entries.end(), x, [](const Vec2& e, double v) { return e.x < v; }) - entries.begin());
  std::size_t left = right;  // entries[left - 1] is the next to the left
  while (left > 0 || right < entries.size()) {
    const bool take_left = left > 0 && (right == entries.size() || x - entries[left - 1].x <= entries[right].x - x);
    const Vec2 e = take_left ? entries[--left] : entries[right++];
    if (free(e)) return e;
  }
  return std::nullopt;
}
}  // namespace

std::optional<Vec2> Clutter::entry_to_pick(int robot, int b_object, const ObjectSet& removed) const {
  return first_entry(entries_[robot], centre(b_object).x, [&](Vec2 e) { return pick_free(e, -1, b_object, removed); });
}

std::optional<Vec2> Clutter::entry_to_pass(int robot, Vec2 b, int b_object, const ObjectSet& removed) const {
  return first_entry(entries_[robot], b.x, [&](Vec2 e) { return pass_free(e, -1, b, b_object, removed); });
}

bool Clutter::corridor_free(Vec2 a, int a_object, Vec2 b, int b_object,
                            const ObjectSet& removed) const {
  for (int k = 0; k < object_count(); ++k) {
    if (k == a_object || k == b_object || removed.contains(k)) continue;
    if (segment_blocked(a, b, centres_[static_cast<std::size_t>(k)],
                        threshold2_[static_cast<std::size_t>(k)]))
      return false;
  }
  return true;
}

bool Clutter::pick_free(Vec2 a, int a_object, int b_object, const ObjectSet& removed) const {
  const Vec2 b = centre(b_object);
  if (params_.rule == TGraphRule::disc) return corridor_free(a, a_object, b, b_object, removed);
  const Vec2 s = standoff_point(a, b, params_.standoff);
  const double rb = radii_[static_cast<std::size_t>(b_object)];
  // The optional zones (TGraphParams): the straight corridor's far end and the palm's stretch.
  // Computed only when a zone is on: pick_free is the T-graph's innermost test.
  const bool palm = params_.palm_half_width > 0.0;
  bool wrist = false;
  Vec2 wrist_end, palm_far, palm_near;
  if (palm || params_.wrist_length > 0.0) {
    const double dx = b.x - a.x, dy = b.y - a.y, length = std::sqrt(dx * dx + dy * dy);
    const double ux = length > 0.0 ? dx / length : 0.0, uy = length > 0.0 ? dy / length : 1.0;
    const auto behind = [&](double d) { return Vec2{b.x - d * ux, b.y - d * uy}; };
    wrist = params_.wrist_length > length;
    wrist_end = behind(params_.wrist_length);
    palm_far = behind(kPalmFar);
    palm_near = behind(kPalmNear);
  }
  for (int k = 0; k < object_count(); ++k) {
    if (k == a_object || k == b_object || removed.contains(k)) continue;
    const auto ku = static_cast<std::size_t>(k);
    if (segment_blocked(a, s, centres_[ku], threshold2_[ku])) return false;
    if (wrist && segment_blocked(wrist_end, a, centres_[ku], threshold2_[ku])) return false;
    if (palm && !(params_.palm_height_clearance > 0.0 && heights_[ku] < heights_[static_cast<std::size_t>(b_object)] - params_.palm_height_clearance)) {
      // (r_k + p + m) in IEEE double as written, left to right.
      const double t = radii_[ku] + params_.palm_half_width + params_.margin;
      if (segment_blocked(palm_far, palm_near, centres_[ku], t * t)) return false;
    }
    // (r_b + r_k + t_f + c) in IEEE double as written, left to right.
    const double f = rb + radii_[ku] + params_.finger_thickness + params_.finger_clearance;
    if (finger_blocked(a, b, centres_[ku], f * f)) return false;
  }
  return true;
}

bool Clutter::pass_free(Vec2 a, int a_object, Vec2 b, int b_object, const ObjectSet& removed) const {
  return corridor_free(a, a_object, b, b_object, removed);
}

bool Clutter::can_access(int robot, int object, const ObjectSet& removed,
                         const ObjectSet& failed) const {
  return approach_from(robot, object, removed, failed).has_value();
}

std::optional<Vec2> Clutter::approach_from(int robot, int object, const ObjectSet& removed,
                                           const ObjectSet& failed) const {
  if (removed.contains(object) || failed.contains(object)) return std::nullopt;
  // Breadth-first over {R_i} and the free nodes (passes); edges tested on demand.
  std::vector<int> frontier{-1};  // -1 is the robot node
  ObjectSet reached;
  auto pos = [&](int n) { return n < 0 ? robot_node(robot) : centre(n); };
  for (std::size_t head = 0; head < frontier.size(); ++head) {
    const int u = frontier[head];
    if (u < 0) {
      if (const auto e = entry_to_pick(robot, object, removed)) return e;
    } else if (pick_free(pos(u), u, object, removed)) {
      return pos(u);
    }
    for (int f = 0; f < object_count(); ++f) {
      if (!removed.contains(f) || reached.contains(f)) continue;
      if (u < 0 ? entry_to_pass(robot, centre(f), f, removed).has_value() : pass_free(pos(u), u, centre(f), f, removed)) {
        reached.insert(f);
        frontier.push_back(f);
      }
    }
  }
  return std::nullopt;
}

TGraph::TGraph(const Clutter& clutter, int robot, const ObjectSet& removed,
               const ObjectSet& failed)
    : robot_(robot) {
  nodes_.push_back(TGraphNode{NodeKind::robot, -1, clutter.robot_node(robot)});
  for (int o = 0; o < clutter.object_count(); ++o)
    nodes_.push_back(TGraphNode{removed.contains(o) ? NodeKind::free : NodeKind::object, o,
                                clutter.centre(o)});
  const auto n = nodes_.size();
  edges_.assign(n * n, 0);
  pick_entry_.assign(n, nodes_[0].position);
  pass_entry_.assign(n, nodes_[0].position);
  auto isolated = [&](const TGraphNode& v) {
    return v.kind == NodeKind::object && failed.contains(v.object);
  };
  const bool disc = clutter.rule() == TGraphRule::disc;
  // An edge of the robot node is free when some entry point's is; it starts there.
  const auto pass_free = [&](std::size_t u, std::size_t v) {
    if (u != 0) return clutter.pass_free(nodes_[u].position, nodes_[u].object, nodes_[v].position, nodes_[v].object, removed);
    const auto e = clutter.entry_to_pass(robot, nodes_[v].position, nodes_[v].object, removed);
    if (e) pass_entry_[v] = pick_entry_[v] = *e;  // the disc rule's picks are its passes
    return e.has_value();
  };
  for (std::size_t u = 0; u < n; ++u) {
    if (isolated(nodes_[u])) continue;
    for (std::size_t v = u + 1; v < n; ++v) {
      if (isolated(nodes_[v])) continue;
      // Passes are symmetric; so are the disc rule's picks, which are its passes.
      if (pass_free(u, v)) {
        edges_[u * n + v] |= kPass;
        edges_[v * n + u] |= kPass;
        if (disc) {
          if (nodes_[v].kind == NodeKind::object) edges_[u * n + v] |= kPick;
          if (nodes_[u].kind == NodeKind::object) edges_[v * n + u] |= kPick;
        }
      }
    }
  }
  if (disc) return;
  for (std::size_t u = 0; u < n; ++u) {
    if (isolated(nodes_[u])) continue;
    for (std::size_t v = 1; v < n; ++v) {
      if (v == u || nodes_[v].kind != NodeKind::object || isolated(nodes_[v])) continue;
      if (u == 0) {
        const auto e = clutter.entry_to_pick(robot, nodes_[v].object, removed);
        if (!e) continue;
        pick_entry_[v] = *e;
      } else if (!clutter.pick_free(nodes_[u].position, nodes_[u].object, nodes_[v].object, removed)) {
        continue;
      }
      edges_[u * n + v] |= kPick;
    }
  }
}

int TGraph::node_of(int object) const {
  for (std::size_t i = 1; i < nodes_.size(); ++i)
    if (nodes_[i].object == object) return static_cast<int>(i);
  return -1;
}

bool TGraph::can_access(int object) const {
  const int target_node = node_of(object);
  if (target_node < 0 || nodes_[static_cast<std::size_t>(target_node)].kind != NodeKind::object)
    return false;
  const int n = static_cast<int>(nodes_.size());
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  std::vector<int> frontier{0};
  seen[0] = 1;
  for (std::size_t head = 0; head < frontier.size(); ++head) {
    const int u = frontier[head];
    if (pick_free(u, target_node)) return true;
    for (int v = 1; v < n; ++v)
      if (!seen[static_cast<std::size_t>(v)] &&
          nodes_[static_cast<std::size_t>(v)].kind == NodeKind::free && pass_free(u, v)) {
        seen[static_cast<std::size_t>(v)] = 1;
        frontier.push_back(v);
      }
  }
  return false;
}

std::optional<Plan> TGraph::plan(int target) const {
  const int goal = node_of(target);
  if (goal < 0 || nodes_[static_cast<std::size_t>(goal)].kind != NodeKind::object)
    return std::nullopt;
  // Dijkstra on labels (present objects, length, node-id sequence), compared
  // lexicographically.  Extending two paths that end at the same node by the
  // same edge keeps their order (up to rounding of the length sums, which is
  // deterministic), so label-setting finds the least label.
  struct Label {
    int count = std::numeric_limits<int>::max();
    double length = 0.0;
    std::vector<int> sequence;  // object ids of the nodes after R_i
    bool operator<(const Label& o) const {
      if (count != o.count) return count < o.count;
      if (length != o.length) return length < o.length;
      return sequence < o.sequence;
    }
  };
  const auto n = nodes_.size();
  // The edge into the target is its pick; into another present object a pick
  // and a pass (the hand goes on through its freed location); into a free node
  // a pass.  (The disc rule's picks are its passes.)
  auto enters = [&](std::size_t u, std::size_t v) {
    const int iu = static_cast<int>(u), iv = static_cast<int>(v);
    if (iv == goal) return pick_free(iu, iv);
    if (nodes_[v].kind == NodeKind::object) return pick_free(iu, iv) && pass_free(iu, iv);
    return pass_free(iu, iv);
  };
  std::vector<Label> label(n);
  std::vector<char> done(n, 0);
  label[0].count = 0;
  for (;;) {
    std::size_t u = n;
    for (std::size_t v = 0; v < n; ++v)
      if (!done[v] && label[v].count != std::numeric_limits<int>::max() &&
          (u == n || label[v] < label[u]))
        u = v;
    if (u == n) return std::nullopt;
    if (static_cast<int>(u) == goal) break;
    done[u] = 1;
    for (std::size_t v = 1; v < n; ++v) {
      if (done[v] || !enters(u, v)) continue;
      Label cand;
      cand.count = label[u].count + (nodes_[v].kind == NodeKind::object ? 1 : 0);
      // From the robot node, the edge starts at its entry point (a pick's, unless v is free).
      const Vec2 from = u == 0 ? entry(static_cast<int>(v), nodes_[v].kind == NodeKind::object) : nodes_[u].position;
      cand.length = label[u].length + distance(from, nodes_[v].position);
      cand.sequence = label[u].sequence;
      cand.sequence.push_back(nodes_[v].object);
      if (cand < label[v]) label[v] = std::move(cand);
    }
  }
  Plan plan;
  plan.robot = robot_;
  plan.length = label[static_cast<std::size_t>(goal)].length;
  for (int object : label[static_cast<std::size_t>(goal)].sequence) {
    const int node = node_of(object);
    if (nodes_[static_cast<std::size_t>(node)].kind == NodeKind::object)
      plan.objects.push_back(object);
  }
  return plan;
}

std::optional<Plan> plan_for_robot(const Clutter& clutter, int robot, const ObjectSet& removed,
                                   const ObjectSet& failed) {
  return TGraph(clutter, robot, removed, failed).plan(clutter.target());
}

}  // namespace duet
