#include "planners/motion/collision_world.hpp"

#include "core/robots.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/panda.hpp"

namespace duet {
namespace {

using Object3 = fcl::CollisionObjectd;
using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;

enum class Kind { shelf, floor, table, object, link, hand };

struct Tag {
  Kind kind = Kind::shelf;
  int robot = 0;   // for link/hand; for an object, the robot carrying it (0: none)
  int object = -1; // for object
  int part = -1;   // for shelf and floor: the slab (kSlabNames); for hand: 1 on a finger box
};

// The shelf's slabs, in the order the world builds them (the failure atlas's words).
constexpr const char* kSlabNames[] = {"floor", "ceiling", "left wall", "right wall", "back wall"};

// A body piece of an arm: geometry, its pose in its link frame, and its tags.
struct Piece {
  int link = 0;                 // index into panda::link_frames
  Eigen::Isometry3d local;      // piece pose in the link frame
  bool capsule = false;         // capsules also keep their segment for the closed-form test
  Eigen::Vector3d a, b;         // segment in the link frame
  double radius = 0.0, radius_env = 0.0;
  mutable Eigen::Vector3d wa, wb;  // segment in the world, set by each check
  double cube_env = 0.0, cube_raw = 0.0;  // FCL's aabb_radius of env and raw (see cube())
  double bound_env = 0.0, bound_raw = 0.0; // a box's half diagonal, inflated and raw (its Bound about its centre)
  double reach = 0.0, reach_env = 0.0;     // a capsule's half length plus its raw / inflated radius
  std::unique_ptr<Object3> env; // inflated, for the environment and the other arm
  std::unique_ptr<Object3> raw; // uninflated, for self-collision
  Tag tag;
};

Eigen::Isometry3d capsule_local(const panda::Capsule& c) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = (c.a + c.b) / 2;
  const Eigen::Vector3d axis = (c.b - c.a).normalized();
  t.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
  return t;
}

std::string describe(const Tag& t, int link) {
  switch (t.kind) {
    case Kind::shelf: return "shelf";
    case Kind::floor: return "shelf floor";
    case Kind::table: return "table of robot " + std::to_string(t.robot);
    case Kind::object: return "object " + std::to_string(t.object) + (t.robot ? " (carried)" : "");
    case Kind::link: return "robot " + std::to_string(t.robot) + " link " + std::to_string(link);
    case Kind::hand: return "robot " + std::to_string(t.robot) + " hand";
  }
  return "?";
}

// The failure atlas's name of an arm's piece or of what it touched (Contact::atlas);
// `front`: a shelf contact within the wall's thickness of the opening.
std::string atlas_part(const Tag& t, int link) {
  switch (t.kind) {
    case Kind::link: return "link " + std::to_string(link);
    case Kind::hand: return t.part == 1 ? "finger" : "hand";
    case Kind::object: return t.robot ? "carried object" : "object " + std::to_string(t.object);
    case Kind::table: return "table";
    case Kind::shelf:
    case Kind::floor: return t.part >= 0 ? kSlabNames[t.part] : "shelf";
  }
  return "?";
}

// What the arm of `robot` touched, seen from it; `front`: the contact point
// of a shelf contact lies within the wall's thickness of the opening.
Contact make_contact(const Tag& a, int link_a, const Tag& b, int link_b, int robot, bool front = false) {
  Contact c;
  c.text = describe(a, link_a) + " / " + describe(b, link_b);
  const auto is_arm = [](const Tag& t) { return t.kind == Kind::link || t.kind == Kind::hand; };
  const auto mine = [&](const Tag& t) { return (is_arm(t) || t.kind == Kind::object) && t.robot == robot; };
  const Tag& other = mine(a) ? b : a;
  if (!mine(a) && !mine(b)) {  // between the other arms and what they carry
    c.kind = Contact::Kind::other_arm;
  } else if (other.kind == Kind::shelf || other.kind == Kind::floor || other.kind == Kind::table) {
    c.kind = Contact::Kind::shelf;
  } else if (other.kind == Kind::object && other.robot == 0) {
    c.kind = Contact::Kind::object;
    c.object = other.object;
  } else if (mine(a) && mine(b)) {
    c.kind = Contact::Kind::self;
  } else {
    c.kind = Contact::Kind::other_arm;
  }
  // The atlas: the piece of `robot`'s arm (or what it carries), then what it touched.
  const Tag& own = mine(a) ? a : b;
  const int own_link = mine(a) ? link_a : link_b;
  switch (c.kind) {
    case Contact::Kind::shelf:
      c.atlas = atlas_part(own, own_link) + " / " + (front && other.kind != Kind::table ? "front edge of the " : "") +
                atlas_part(other, 0);
      break;
    case Contact::Kind::object: c.atlas = atlas_part(own, own_link) + " / " + atlas_part(other, 0); break;
    case Contact::Kind::self: c.atlas = atlas_part(a, link_a) + " / " + atlas_part(b, link_b); break;
    default:
      c.atlas = mine(a) || mine(b) ? atlas_part(own, own_link) + " / robot " + std::to_string(other.robot)
                                   : "robot " + std::to_string(a.robot) + " / robot " + std::to_string(b.robot);
  }
  return c;
}

// A carried object whose axis has this cosine with the vertical, beyond the bound.
Contact tilted(int object, int robot, double cos_vertical) {
  Contact c;
  c.kind = Contact::Kind::tilt;
  c.object = object;
  const double deg = std::acos(std::clamp(cos_vertical, -1.0, 1.0)) * 180.0 / std::numbers::pi;
  c.text = "object " + std::to_string(object) + " (carried by robot " + std::to_string(robot) + ") tilted " +
           std::to_string(static_cast<int>(std::lround(deg))) + " deg";
  return c;
}

struct Query {
  std::span<const Exemption> exempt;
  const Tag* a = nullptr;
  const Tag* b = nullptr;
  const Object3* oa = nullptr;  // the pair's objects
  const Object3* ob = nullptr;
  bool hit = false;
  fcl::CollisionRequestd request;
};

// Squared distance between segments p0p1 and q0q1 (Ericson, Real-Time
// Collision Detection, 5.1.9).  Capsule pairs use this closed form instead of
// FCL's GJK path, which costs about 40 times more per pair.
double segment_distance2(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                         const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  constexpr double eps = 1e-18;
  if (a <= eps && e <= eps) return r.squaredNorm();
  if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > eps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + d1 * s - (q0 + d2 * t)).squaredNorm();
}

bool capsules_touch(const Piece& x, double rx, const Piece& y, double ry) {
  const double r = rx + ry;
  return segment_distance2(x.wa, x.wb, y.wa, y.wb) < r * r;
}

bool allowed_contact(const Tag& a, const Tag& b, const Query& q) {
  // The lift right after a grasp and the lowering onto a slot: the carried
  // object leaves the floor, or comes to rest on a table.
  auto support = [&](const Tag& obj, const Tag& floor) {
    if (obj.kind != Kind::object || obj.robot == 0 || (floor.kind != Kind::floor && floor.kind != Kind::table))
      return false;
    for (const Exemption& e : q.exempt)
      if (e.object == Exemption::kSupport && e.robot == obj.robot) return true;
    return false;
  };
  if (support(a, b) || support(b, a)) return true;
  auto pair = [&](const Tag& arm, const Tag& obj) {
    if (obj.kind != Kind::object) return false;
    // A carried object touches its own hand and fingers.
    if (arm.kind == Kind::hand && obj.robot == arm.robot && obj.robot != 0) return true;
    // The approach of a pick: the hand and fingers may enclose the target.
    if (arm.kind != Kind::hand) return false;
    for (const Exemption& e : q.exempt)
      if (arm.robot == e.robot && obj.object == e.object) return true;
    return false;
  };
  return pair(a, b) || pair(b, a);
}

// FCL's narrow phase on one pair, in the order given (both checkers use it).
bool narrow_touch(const Object3* a, const Object3* b, const fcl::CollisionRequestd& request) {
  fcl::CollisionResultd result;
  return fcl::collide(a, b, request, result) > 0;
}

bool collide_callback(Object3* o1, Object3* o2, void* data) {
  auto* q = static_cast<Query*>(data);
  const Tag& a = *static_cast<const Tag*>(o1->getUserData());
  const Tag& b = *static_cast<const Tag*>(o2->getUserData());
  if (allowed_contact(a, b, *q)) return false;
  if (narrow_touch(o1, o2, q->request)) {
    q->hit = true;
    q->a = &a;
    q->b = &b;
    q->oa = o1;
    q->ob = o2;
    return true;  // stop
  }
  return false;
}

// The box FCL 0.7 gives an object at pose t (CollisionObject::computeAABB),
// for a geometry whose local box is centred at its origin: a cube of half
// side aabb_radius about the origin when t rotates, the local box moved when
// it does not.  Reproduced, not approximated, so that the fast check tests
// exactly the pairs FCL's broad phase passes to the narrow phase.
fcl::AABBd cube(const Eigen::Isometry3d& t, const fcl::CollisionGeometryd& g) {
  fcl::AABBd box;
  if (t.linear().isIdentity()) {
    box = fcl::translate(g.aabb_local, Eigen::Vector3d(t.translation()));
  } else {
    const Eigen::Vector3d centre = t * g.aabb_center, delta = Eigen::Vector3d::Constant(g.aabb_radius);
    box.min_ = centre - delta;
    box.max_ = centre + delta;
  }
  return box;
}

constexpr std::size_t kPieces = 16;  // arm pieces the fast check holds, at most

// An axis-aligned box with FCL's AABB::overlap (closed intervals), here so
// that it inlines.
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
  static Box of(const fcl::AABBd& b) { return {b.min_, b.max_}; }
  static Box about(const Eigen::Vector3d& centre, double half) {
    return {centre.array() - half, centre.array() + half};
  }
  Box& operator+=(const Box& o) {
    lo = lo.cwiseMin(o.lo);
    hi = hi.cwiseMax(o.hi);
    return *this;
  }
};

inline bool overlap(const Box& a, const Box& b) {
  return !(a.lo.x() > b.hi.x() || a.lo.y() > b.hi.y() || a.lo.z() > b.hi.z() || a.hi.x() < b.lo.x() ||
           a.hi.y() < b.lo.y() || a.hi.z() < b.lo.z());
}

// A capsule that holds a shape (a segment and a radius, in the world): the
// fast check's proof that two shapes are apart before FCL is asked.
struct Bound {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
};

// How far apart a bound must show two shapes before FCL is not asked: far
// beyond FCL's own tolerance (libccd's 1e-6), so that FCL would say apart too.
constexpr double kApart = 1e-5;  // m

bool apart(const Bound& x, const Bound& y) {
  const double d = x.radius + y.radius + kApart;
  return segment_distance2(x.a, x.b, y.a, y.b) > d * d;
}

// Against a box that is its own FCL box (the shelf's slabs and the tables,
// never rotated): the bound's box clear of it.
bool apart(const Bound& x, const Box& box) {
  const Eigen::Vector3d lo = x.a.cwiseMin(x.b).array() - (x.radius + kApart);
  const Eigen::Vector3d hi = x.a.cwiseMax(x.b).array() + (x.radius + kApart);
  return (lo.array() > box.hi.array()).any() || (hi.array() < box.lo.array()).any();
}

// An upright or tilted cylinder of radius r and height h at `pose`: within
// r of its axis segment.
Bound cylinder_bound(const Eigen::Isometry3d& pose, double r, double h) {
  return {pose * Eigen::Vector3d(0, 0, -h / 2), pose * Eigen::Vector3d(0, 0, h / 2), r};
}

// An obstacle of the environment as the fast check sees it: FCL's box of it
// (the one its dynamic tree holds), the object for the narrow phase, and a
// shape that holds it.
struct Obstacle {
  Box box;  // FCL's, as its dynamic tree holds it
  Object3* object = nullptr;
  const Tag* tag = nullptr;
  bool slab = false;  // a box, the shelf's or a table: box is the shape itself
  Bound bound;        // otherwise (an object)
};

}  // namespace

struct CollisionWorld::Impl {
  // Whether the contact of a pair found by collide_callback, if it is with a
  // shelf slab, lies within the wall's thickness of the opening (y = 0): the
  // slab's front edge (the failure atlas; diagnostics only, so FCL is asked
  // for the contact point here and nowhere else).
  bool at_front(const Query& q) const {
    const bool slab_a = q.a->kind == Kind::shelf || q.a->kind == Kind::floor;
    const bool slab_b = q.b->kind == Kind::shelf || q.b->kind == Kind::floor;
    if (!slab_a && !slab_b) return false;
    fcl::CollisionRequestd request(1, true);
    fcl::CollisionResultd result;
    if (fcl::collide(q.oa, q.ob, request, result) == 0) return false;
    return result.getContact(0).pos.y() < scene.shelf.wall;
  }
  Scene scene;
  Instance instance;
  CollisionMargins margins;
  std::vector<std::unique_ptr<Object3>> shelf;
  std::vector<std::unique_ptr<Object3>> objects;  // by id
  std::vector<std::unique_ptr<Object3>> carried_geometry;  // by id: inflated by the hand's margin, used while carried
  std::vector<Tag> object_tags;
  std::vector<Eigen::Isometry3d> object_pose;      // world pose of each cylinder's centre
  std::vector<char> in_manager;
  PerRobot<int> carried;                           // object id or -1
  PerRobot<Eigen::Isometry3d> grasp;               // object pose in the TCP frame
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> env;
  PerRobot<std::vector<Piece>> arms;
  PerRobot<Eigen::Isometry3d> bases;
  std::vector<std::pair<int, int>> self_pairs;     // piece indices checked for self-collision
  // The fast check's split of self_pairs.  Capsule pairs: each capsule's
  // partners are one run of pieces [from, to), whose spheres (half length
  // plus radius, and 1e-9 for rounding: spheres that far apart make the
  // closed form say apart too) are tested in one loop without branches.
  struct SelfRun {
    std::size_t i, from, to;
  };
  std::vector<SelfRun> self_runs;
  // (2 reach)^2 of pieces i and j, compared with |(a_i + b_i) - (a_j + b_j)|^2.
  std::array<std::array<double, kPieces>, kPieces> self_reach2x4{};
  // A capsule and a finger box, with the square of the reach of spheres about
  // them (the capsule inflated, the box raw, as contact() tests them) and kApart.
  struct BoxPair {
    std::size_t capsule, box;
    double reach2;
    bool capsule_first;  // FCL is asked in the pair's order, as contact() asks it
  };
  std::vector<BoxPair> self_boxes;
  std::vector<Tag> shelf_tags;
  double min_upright_cos = -2.0;  // cos of carried_tilt_max_deg; below -1: no bound
  std::vector<Obstacle> obstacles;  // what env holds, in the fast check's form
  std::uint64_t version = 0;        // counts changes of the world (objects removed, grasped, released)

  // One arm placed by the fast check, with what depends on it alone; kept
  // while the arm's configuration and the world stay the same.
  struct ArmState {
    bool known = false;
    std::uint64_t version = 0;
    JointVector q{};
    std::array<Eigen::Isometry3d, 11> world;  // panda::link_frames in the world
    std::array<Box, kPieces> box;            // FCL's box of each piece's inflated geometry
    std::array<char, kPieces> posed{};       // its FCL objects hold this pose
    Box arm_box;                             // of the pieces and the carried object
    std::array<Bound, kPieces> bound;        // of each piece's inflated geometry
    std::array<double, kPieces> mx, my, mz;  // a capsule's wa + wb: twice its centre
    bool carries = false, tilted = false;
    Object3* carried = nullptr;              // its FCL object, at its pose
    Box carried_box;
    Bound carried_bound;
    int self = -1, env = -1;                 // unknown, free, touching
    std::vector<Exemption> env_exempt;       // the exemptions env was found with
  };
  mutable PerRobot<ArmState> arm_state;  // by robot

  ArmState& place(int robot, const JointVector& q) const;
  const Object3* posed(int robot, ArmState& st, std::size_t piece) const;
  bool self_touch(int robot, ArmState& st, const Query& query) const;
  bool env_touch(int robot, ArmState& st, const Query& query) const;
  void changed() {
    ++version;
    list_obstacles();
  }

  // The obstacles as env holds them: the shelf, then the objects in it.
  void list_obstacles() {
    obstacles.clear();
    for (std::size_t i = 0; i < shelf.size(); ++i)
      obstacles.push_back({Box::of(shelf[i]->getAABB()), shelf[i].get(), &shelf_tags[i], true, {}});
    for (std::size_t i = 0; i < objects.size(); ++i)
      if (in_manager[i]) {
        const Object& o = instance.objects[i];
        obstacles.push_back(
            {Box::of(objects[i]->getAABB()), objects[i].get(), &object_tags[i], false, cylinder_bound(object_pose[i], o.r, o.h)});
      }
  }

  Eigen::Isometry3d tcp(int robot, const JointVector& q) const {
    return bases[robot] * panda::tcp_pose(q.data());
  }
};

CollisionWorld::CollisionWorld(const Scene& scene, const Instance& instance, CollisionMargins margins)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  w.scene = scene;
  w.instance = instance;
  w.margins = margins;
  if (scene.carried_tilt_max_deg) w.min_upright_cos = std::cos(*scene.carried_tilt_max_deg * std::numbers::pi / 180.0);
  w.env = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();

  // The shelf: floor, ceiling, side walls and back wall around the interior box.
  const Shelf& s = scene.shelf;
  const double t = s.wall, half = s.width / 2;
  struct Slab {
    Eigen::Vector3d centre, size;
  };
  const Slab slabs[] = {
      {{0, s.depth / 2 + t / 2, -t / 2}, {s.width + 2 * t, s.depth + t, t}},               // floor
      {{0, s.depth / 2 + t / 2, s.height + t / 2}, {s.width + 2 * t, s.depth + t, t}},     // ceiling
      {{-half - t / 2, s.depth / 2 + t / 2, s.height / 2}, {t, s.depth + t, s.height}},    // left wall
      {{half + t / 2, s.depth / 2 + t / 2, s.height / 2}, {t, s.depth + t, s.height}},     // right wall
      {{0, s.depth + t / 2, s.height / 2}, {s.width, t, s.height}},                       // back wall
  };
  std::vector<Slab> boxes(std::begin(slabs), std::end(slabs));
  w.shelf_tags.assign(std::size(slabs), Tag{Kind::shelf, 0, -1});
  for (std::size_t i = 0; i < std::size(slabs); ++i) w.shelf_tags[i].part = static_cast<int>(i);
  w.shelf_tags[0].kind = Kind::floor;  // a carried object may leave it during a lift
  // The tables under the place slots (core/scene.hpp, place_tables).
  for (const PlaceTable& table : place_tables(scene)) {
    const Eigen::Vector3d lo(table.lo.x, table.lo.y, table.lo.z), hi(table.hi.x, table.hi.y, table.hi.z);
    boxes.push_back(Slab{(lo + hi) / 2, hi - lo});
    w.shelf_tags.push_back(Tag{Kind::table, table.robot, -1});
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    auto geometry = std::make_shared<fcl::Boxd>(boxes[i].size);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = boxes[i].centre;
    auto obj = std::make_unique<Object3>(geometry, pose);
    obj->computeAABB();
    obj->setUserData(&w.shelf_tags[i]);
    w.env->registerObject(obj.get());
    w.shelf.push_back(std::move(obj));
  }
  // The objects, upright cylinders standing on the shelf floor.
  const auto n = static_cast<std::size_t>(instance.object_count());
  w.object_tags.resize(n);
  w.object_pose.resize(n);
  w.in_manager.assign(n, 1);
  for (const Object& o : instance.objects) {
    const auto i = static_cast<std::size_t>(o.id);
    w.object_tags[i] = Tag{Kind::object, 0, o.id};
    w.object_pose[i] = Eigen::Isometry3d::Identity();
    w.object_pose[i].translation() = Eigen::Vector3d(o.x, o.y, o.h / 2);
    auto obj = std::make_unique<Object3>(std::make_shared<fcl::Cylinderd>(o.r, o.h), w.object_pose[i]);
    obj->computeAABB();
    obj->setUserData(&w.object_tags[i]);
    w.env->registerObject(obj.get());
    w.objects.push_back(std::move(obj));
    // A carried object keeps the hand's safety margin (DESIGN §8).
    auto carried = std::make_unique<Object3>(
        std::make_shared<fcl::Cylinderd>(o.r + margins.hand, o.h + 2 * margins.hand), w.object_pose[i]);
    carried->setUserData(&w.object_tags[i]);
    w.carried_geometry.push_back(std::move(carried));
  }
  w.env->setup();
  w.list_obstacles();

  // The arms.
  for (const RobotSetup& r : scene.robots) {
    w.bases.push_back(panda::base_in_world(r));
    w.carried.push_back(-1);
    w.grasp.push_back(Eigen::Isometry3d::Identity());
    std::vector<Piece> pieces;
    for (const panda::Capsule& c : panda::capsules()) {
      Piece p;
      p.link = c.link;
      p.local = capsule_local(c);
      const double length = (c.b - c.a).norm();
      const bool hand = c.link == 9;
      const double margin = hand ? margins.hand : margins.links;
      p.capsule = true;
      p.a = c.a;
      p.b = c.b;
      p.radius = c.radius;
      p.radius_env = c.radius + margin;
      p.reach = length / 2 + c.radius;
      p.reach_env = length / 2 + p.radius_env;
      p.tag = Tag{hand ? Kind::hand : Kind::link, r.id, -1};
      p.env = std::make_unique<Object3>(std::make_shared<fcl::Capsuled>(c.radius + margin, length));
      p.raw = std::make_unique<Object3>(std::make_shared<fcl::Capsuled>(c.radius, length));
      pieces.push_back(std::move(p));
    }
    for (const panda::Box& b : panda::finger_boxes()) {
      Piece p;
      p.link = b.link;
      p.local = Eigen::Isometry3d::Identity();
      p.local.translation() = b.centre;
      p.tag = Tag{Kind::hand, r.id, -1, 1};
      const Eigen::Vector3d grown = b.size + Eigen::Vector3d::Constant(2 * margins.hand);
      p.env = std::make_unique<Object3>(std::make_shared<fcl::Boxd>(grown));
      p.raw = std::make_unique<Object3>(std::make_shared<fcl::Boxd>(b.size));
      p.bound_env = grown.norm() / 2;
      p.bound_raw = b.size.norm() / 2;
      pieces.push_back(std::move(p));
    }
    if (pieces.size() > kPieces)
      throw std::logic_error("CollisionWorld: more arm pieces than the fast check holds");
    w.arms.push_back(std::move(pieces));
    w.arm_state.push_back({});
  }
  for (auto& pieces : w.arms)
    for (Piece& p : pieces) {
      p.env->setUserData(&p.tag);
      p.raw->setUserData(&p.tag);
      p.cube_env = p.env->collisionGeometry()->aabb_radius;
      p.cube_raw = p.raw->collisionGeometry()->aabb_radius;
      // place() centres a capsule's cube on its segment's midpoint: the cube
      // must hold the capsule with room for rounding.
      if (p.capsule && p.cube_env < p.reach_env + 1e-3)
        throw std::logic_error("CollisionWorld: a capsule's box does not hold it with room to spare");
    }
  // Self-collision pairs: bodies at least three links apart.  As in MoveIt's
  // Panda SRDF, nearer pairs are not checked: the coarse capsules of links one
  // or two apart overlap at poses the real arm reaches (link 1 / link 3 at q2
  // beyond 1.3 rad, for one).
  const std::vector<Piece>& first = w.arms[1];  // every arm has the same pieces
  for (std::size_t i = 0; i < first.size(); ++i)
    for (std::size_t j = i + 1; j < first.size(); ++j)
      if (panda::self_collision_pair(first[i].link, first[j].link))
        w.self_pairs.push_back({static_cast<int>(i), static_cast<int>(j)});
  for (const auto& [i, j] : w.self_pairs) {
    const Piece& pi = first[static_cast<std::size_t>(i)];
    const Piece& pj = first[static_cast<std::size_t>(j)];
    const auto ui = static_cast<std::size_t>(i), uj = static_cast<std::size_t>(j);
    if (pi.capsule && pj.capsule) {
      const double reach = pi.reach + pj.reach + 1e-9;
      w.self_reach2x4[ui][uj] = 4 * (reach * reach);
      if (!w.self_runs.empty() && w.self_runs.back().i == ui && w.self_runs.back().to == uj) {
        ++w.self_runs.back().to;
      } else {
        w.self_runs.push_back({ui, uj, uj + 1});
      }
    } else {
      const bool capsule_first = pi.capsule;
      const Piece& c = capsule_first ? pi : pj;
      const Piece& b = capsule_first ? pj : pi;
      if (!c.capsule || b.capsule) throw std::logic_error("CollisionWorld: a self-collision pair of two boxes");
      const double reach = c.reach_env + b.bound_raw + kApart;
      w.self_boxes.push_back({capsule_first ? ui : uj, capsule_first ? uj : ui, reach * reach, capsule_first});
    }
  }
}

CollisionWorld::~CollisionWorld() = default;

const Scene& CollisionWorld::scene() const { return impl_->scene; }
const Instance& CollisionWorld::instance() const { return impl_->instance; }

void CollisionWorld::remove_objects(const ObjectSet& objects) {
  Impl& w = *impl_;
  bool changed = false;
  for (std::size_t i = 0; i < w.objects.size(); ++i)
    if (objects.contains(static_cast<int>(i)) && w.in_manager[i]) {
      w.env->unregisterObject(w.objects[i].get());
      w.in_manager[i] = 0;
      changed = true;
    }
  if (changed) {
    w.env->update();
    w.changed();
  }
}

void CollisionWorld::grasp(int robot, int object, const JointVector& q) {
  Impl& w = *impl_;
  const auto i = static_cast<std::size_t>(object);
  w.grasp[robot] = w.tcp(robot, q).inverse() * w.object_pose[i];
  w.carried[robot] = object;
  w.object_tags[i].robot = robot;
  if (w.in_manager[i]) {
    w.env->unregisterObject(w.objects[i].get());
    w.in_manager[i] = 0;
    w.env->update();
    w.changed();
  }
}

void CollisionWorld::release(int robot, const JointVector& q) {
  Impl& w = *impl_;
  const int object = w.carried[robot];
  if (object < 0) return;
  const auto i = static_cast<std::size_t>(object);
  w.object_pose[i] = w.tcp(robot, q) * w.grasp[robot];
  w.objects[i]->setTransform(w.object_pose[i]);
  w.objects[i]->computeAABB();  // FCL 0.7: setTransform does not update the box
  w.object_tags[i].robot = 0;
  w.carried[robot] = -1;
  w.env->registerObject(w.objects[i].get());
  w.in_manager[i] = 1;
  w.env->update();
  w.changed();
}

Eigen::Isometry3d CollisionWorld::object_pose(int object) const {
  return impl_->object_pose[static_cast<std::size_t>(object)];
}

int CollisionWorld::carried_by(int robot) const { return impl_->carried[robot]; }

Eigen::Isometry3d CollisionWorld::tcp_in_world(int robot, const JointVector& q) const { return impl_->tcp(robot, q); }

double CollisionWorld::carried_upright_cos(int robot, const JointVector& q) const {
  const Impl& w = *impl_;
  if (w.carried[robot] < 0) return 1.0;
  return (w.tcp(robot, q).linear() * w.grasp[robot].linear().col(2)).z();
}

namespace {
std::atomic<bool> reference_checks{false};
}  // namespace

void CollisionWorld::use_reference_checks(bool on) { reference_checks = on; }

// The fast check (docs/performance.md): the same geometry, the same closed-form capsule
// test and the same FCL narrow-phase calls on the same pairs as contact(),
// so the same answer; but FCL's boxes are reproduced from the pieces'
// positions alone, the dynamic tree is replaced by a list filtered by the
// box of each whole arm, no FCL object is moved unless a narrow-phase call
// needs it, what depends on one arm alone is kept while its configuration
// repeats (an arm that does not move in a query), and no diagnostic is built.
bool CollisionWorld::valid(std::span<const ArmPose> arms, std::span<const Exemption> exempt) const {
  return fast_check(arms, exempt, false);
}

bool CollisionWorld::arms_apart(std::span<const ArmPose> arms) const { return fast_check(arms, {}, true); }

Contact CollisionWorld::contact(std::span<const ArmPose> arms, std::span<const Exemption> exempt) const {
  return reference_check(arms, exempt, false);
}

Contact CollisionWorld::contact_between(std::span<const ArmPose> arms) const { return reference_check(arms, {}, true); }

bool CollisionWorld::fast_check(std::span<const ArmPose> arms, std::span<const Exemption> exempt, bool between) const {
  constexpr std::size_t kArms = 8;
  if (reference_checks.load(std::memory_order_relaxed) || arms.size() > kArms)
    return !reference_check(arms, exempt, between);
  const Impl& w = *impl_;
  Query query;
  query.exempt = exempt;
  const auto narrow = [&](const Object3* a, const Object3* b) { return narrow_touch(a, b, query.request); };
  std::array<Impl::ArmState*, kArms> state{};
  for (std::size_t k = 0; k < arms.size(); ++k) {
    state[k] = &w.place(arms[k].robot, arms[k].q);
    if (state[k]->tilted && !between) return false;
  }
  // Self-collision: raw capsules of non-adjacent links.
  for (std::size_t k = 0; k < arms.size() && !between; ++k) {
    Impl::ArmState& st = *state[k];
    if (st.self < 0) st.self = w.self_touch(arms[k].robot, st, query) ? 1 : 0;
    if (st.self) return false;
  }
  // Arm against arm.
  for (std::size_t x = 0; x < arms.size(); ++x)
    for (std::size_t y = x + 1; y < arms.size(); ++y) {
      Impl::ArmState& sx = *state[x];
      Impl::ArmState& sy = *state[y];
      if (!overlap(sx.arm_box, sy.arm_box)) continue;
      const int rx = arms[x].robot, ry = arms[y].robot;
      const auto& px = w.arms[rx];
      const auto& py = w.arms[ry];
      for (std::size_t i = 0; i < px.size(); ++i) {
        if (!overlap(sx.box[i], sy.arm_box)) continue;
        const Piece& a = px[i];
        for (std::size_t j = 0; j < py.size(); ++j) {
          if (!overlap(sx.box[i], sy.box[j])) continue;
          const Piece& b = py[j];
          const bool touch = a.capsule && b.capsule ? capsules_touch(a, a.radius_env, b, b.radius_env)
                                                    : !apart(sx.bound[i], sy.bound[j]) &&
                                                          narrow(w.posed(rx, sx, i), w.posed(ry, sy, j));
          if (touch) return false;
        }
      }
    }
  // The environment: what each arm and its carried object touch.
  for (std::size_t k = 0; k < arms.size() && !between; ++k) {
    Impl::ArmState& st = *state[k];
    if (st.env < 0 || !std::equal(exempt.begin(), exempt.end(), st.env_exempt.begin(), st.env_exempt.end(),
                                  [](const Exemption& a, const Exemption& b) {
                                    return a.robot == b.robot && a.object == b.object;
                                  })) {
      st.env = w.env_touch(arms[k].robot, st, query) ? 1 : 0;
      st.env_exempt.assign(exempt.begin(), exempt.end());
    }
    if (st.env) return false;
  }
  // Carried objects against the arms (their own hand aside).
  for (std::size_t c = 0; c < arms.size(); ++c) {
    const Impl::ArmState& carrier = *state[c];
    if (!carrier.carries) continue;
    const Object3* obj = carrier.carried;
    const Tag& tag = *static_cast<const Tag*>(obj->getUserData());
    for (std::size_t k = 0; k < arms.size(); ++k) {
      if (between && k == c) continue;
      Impl::ArmState& st = *state[k];
      if (!overlap(st.arm_box, carrier.carried_box)) continue;
      const auto& pieces = w.arms[arms[k].robot];
      for (std::size_t i = 0; i < pieces.size(); ++i)
        if (overlap(st.box[i], carrier.carried_box) && !allowed_contact(pieces[i].tag, tag, query) &&
            !apart(st.bound[i], carrier.carried_bound) && narrow(w.posed(arms[k].robot, st, i), obj))
          return false;
    }
  }
  // Carried objects against each other (two arms each carrying, DESIGN §8).
  for (std::size_t c = 0; c < arms.size(); ++c)
    for (std::size_t d = c + 1; d < arms.size(); ++d) {
      const Impl::ArmState& x = *state[c];
      const Impl::ArmState& y = *state[d];
      if (x.carries && y.carries && overlap(x.carried_box, y.carried_box) && !apart(x.carried_bound, y.carried_bound) &&
          narrow(x.carried, y.carried))
        return false;
    }
  return true;
}

CollisionWorld::Impl::ArmState& CollisionWorld::Impl::place(int robot, const JointVector& q) const {
  ArmState& st = arm_state[robot];
  if (st.known && st.version == version && st.q == q) return st;
  st.known = true;
  st.version = version;
  st.q = q;
  st.posed.fill(0);
  st.carries = st.tilted = false;
  st.carried = nullptr;
  st.self = st.env = -1;
  // The world frames directly (not base x link_frames), as contact() has
  // them: the same bits, so the same answers even where FCL's are noisy.
  panda::world_link_frames(bases[robot], q.data(), st.world);
  const std::vector<Piece>& pieces = arms[robot];
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Piece& p = pieces[i];
    const Eigen::Isometry3d& link = st.world[static_cast<std::size_t>(p.link)];
    // FCL's box of the piece at pose link * p.local: the cube about that
    // pose's origin (at an identity rotation, which no arm piece meets in
    // practice, FCL's box is the tighter local one: then this cube passes a
    // pair more to the narrow phase, never one fewer).  A capsule's centre is
    // its segment's midpoint, equal to link * p.local.translation() but for
    // rounding; the cube holds the capsule with 6 mm or more to spare, so a
    // rounding's shift decides no pair.
    if (p.capsule) {
      p.wa = link * p.a;
      p.wb = link * p.b;
      st.bound[i] = {p.wa, p.wb, p.radius_env};
      const Eigen::Vector3d m = p.wa + p.wb;
      st.mx[i] = m.x();
      st.my[i] = m.y();
      st.mz[i] = m.z();
      st.box[i] = Box::about(m * 0.5, p.cube_env);
    } else {
      const Eigen::Vector3d centre = link * p.local.translation();
      st.box[i] = Box::about(centre, p.cube_env);
      st.bound[i] = {centre, centre, p.bound_env};
    }
    if (i == 0) st.arm_box = st.box[i];
    else st.arm_box += st.box[i];
  }
  const int object = carried[robot];
  if (object >= 0) {
    Object3* obj = carried_geometry[static_cast<std::size_t>(object)].get();
    const Eigen::Isometry3d pose = st.world[10] * grasp[robot];
    st.tilted = pose.linear()(2, 2) < min_upright_cos;
    obj->setTransform(pose);
    st.carries = true;
    st.carried = obj;
    st.carried_box = Box::of(cube(pose, *obj->collisionGeometry()));
    const Object& o = instance.objects[static_cast<std::size_t>(object)];
    st.carried_bound = cylinder_bound(pose, o.r + margins.hand, o.h + 2 * margins.hand);
    st.arm_box += st.carried_box;
  }
  return st;
}

const Object3* CollisionWorld::Impl::posed(int robot, ArmState& st, std::size_t i) const {
  const Piece& p = arms[robot][i];
  if (!st.posed[i]) {
    const Eigen::Isometry3d pose = st.world[static_cast<std::size_t>(p.link)] * p.local;
    p.env->setTransform(pose);
    if (!p.capsule) p.raw->setTransform(pose);
    st.posed[i] = 1;
  }
  return p.env.get();
}

bool CollisionWorld::Impl::self_touch(int robot, ArmState& st, const Query& query) const {
  const auto& pieces = arms[robot];
  // Capsule pairs: spheres about them first, a run of partners in one loop
  // without branches (on the centres place() keeps), then the closed form
  // where the spheres do not show a pair apart (rare: 1 in 30 placements).
  for (const SelfRun& run : self_runs) {
    const double x = st.mx[run.i], y = st.my[run.i], z = st.mz[run.i];
    const double* reach2x4 = self_reach2x4[run.i].data();
    bool near = false;
    for (std::size_t j = run.from; j < run.to; ++j) {
      const double dx = st.mx[j] - x, dy = st.my[j] - y, dz = st.mz[j] - z;
      near |= dx * dx + dy * dy + dz * dz <= reach2x4[j];
    }
    if (!near) continue;
    const Piece& pi = pieces[run.i];
    for (std::size_t j = run.from; j < run.to; ++j) {
      const double dx = st.mx[j] - x, dy = st.my[j] - y, dz = st.mz[j] - z;
      if (dx * dx + dy * dy + dz * dz <= reach2x4[j] && capsules_touch(pi, pi.radius, pieces[j], pieces[j].radius))
        return true;
    }
  }
  // A capsule (inflated, as contact() has it) against a finger box (raw):
  // spheres about both first, then FCL's boxes, the bounds and FCL.  Spheres
  // apart by kApart hold the bounds apart by as much, so the answer is the same.
  for (const BoxPair& pair : self_boxes) {
    const Eigen::Vector3d centre(st.mx[pair.capsule] * 0.5, st.my[pair.capsule] * 0.5, st.mz[pair.capsule] * 0.5);
    const Eigen::Vector3d& box_centre = st.bound[pair.box].a;  // place() keeps a box's centre there
    if ((centre - box_centre).squaredNorm() > pair.reach2) continue;
    const Piece& pc = pieces[pair.capsule];
    const Piece& pb = pieces[pair.box];
    if (!overlap(st.box[pair.capsule], Box::about(box_centre, pb.cube_raw))) continue;
    if (apart(st.bound[pair.capsule], Bound{box_centre, box_centre, pb.bound_raw})) continue;
    posed(robot, st, pair.capsule);
    posed(robot, st, pair.box);
    const bool touch = pair.capsule_first ? narrow_touch(pc.env.get(), pb.raw.get(), query.request)
                                          : narrow_touch(pb.raw.get(), pc.env.get(), query.request);
    if (touch) return true;
  }
  return false;
}

bool CollisionWorld::Impl::env_touch(int robot, ArmState& st, const Query& query) const {
  std::array<const Obstacle*, 64> near;  // the first count are set
  std::size_t count = 0;
  bool all = true;
  for (const Obstacle& o : obstacles)
    if (overlap(o.box, st.arm_box)) {
      if (count == near.size()) {
        all = false;
        break;
      }
      near[count++] = &o;
    }
  const auto& pieces = arms[robot];
  const auto test = [&](const Obstacle& o, const Box& box, const Bound& bound, const Tag& tag, auto&& object) {
    if (!overlap(o.box, box) || allowed_contact(*o.tag, tag, query)) return false;
    if (o.slab ? apart(bound, o.box) : apart(bound, o.bound)) return false;
    return narrow_touch(o.object, object(), query.request);
  };
  const auto each_near = [&](auto&& f) {
    if (all) {
      for (std::size_t n = 0; n < count; ++n)
        if (f(*near[n])) return true;
      return false;
    }
    for (const Obstacle& o : obstacles)
      if (f(o)) return true;
    return false;
  };
  for (std::size_t i = 0; i < pieces.size(); ++i)
    if (each_near([&](const Obstacle& o) { return test(o, st.box[i], st.bound[i], pieces[i].tag, [&] { return posed(robot, st, i); }); }))
      return true;
  if (st.carries) {
    const Object3* obj = st.carried;
    const Tag& tag = *static_cast<const Tag*>(obj->getUserData());
    if (each_near([&](const Obstacle& o) { return test(o, st.carried_box, st.carried_bound, tag, [&] { return obj; }); })) return true;
  }
  return false;
}

Contact CollisionWorld::reference_check(std::span<const ArmPose> arms, std::span<const Exemption> exempt,
                                        bool between) const {
  const Impl& w = *impl_;
  // This check moves the FCL objects and the pieces' segments: the fast
  // check's placements are stale after it.
  for (Impl::ArmState& st : w.arm_state) st.known = false;
  const int robot = arms.empty() ? 0 : arms.back().robot;
  Query query;
  query.exempt = exempt;
  // Place every piece of every arm (and its carried object) in the world.
  std::vector<Object3*> carried;
  for (const ArmPose& arm : arms) {
    std::array<Eigen::Isometry3d, 11> frames;  // in the world, as the fast check has them
    panda::world_link_frames(w.bases[arm.robot], arm.q.data(), frames);
    for (const Piece& p : w.arms[arm.robot]) {
      const Eigen::Isometry3d& link = frames[static_cast<std::size_t>(p.link)];
      const Eigen::Isometry3d pose = link * p.local;
      p.env->setTransform(pose);
      p.env->computeAABB();
      if (p.capsule) {
        p.wa = link * p.a;
        p.wb = link * p.b;
      } else {
        p.raw->setTransform(pose);
        p.raw->computeAABB();
      }
    }
    const int object = w.carried[arm.robot];
    if (object >= 0) {
      Object3* obj = w.carried_geometry[static_cast<std::size_t>(object)].get();
      const Eigen::Isometry3d pose = frames[10] * w.grasp[arm.robot];
      // Upright within the bound: the cylinder's axis (its z) against the world's vertical.
      if (!between && pose.linear()(2, 2) < w.min_upright_cos) return tilted(object, arm.robot, pose.linear()(2, 2));
      obj->setTransform(pose);
      obj->computeAABB();
      carried.push_back(obj);
    }
  }
  // Self-collision: raw capsules of non-adjacent links.
  for (const ArmPose& arm : arms) {
    if (between) break;
    const auto& pieces = w.arms[arm.robot];
    for (const auto& [i, j] : w.self_pairs) {
      const Piece& pi = pieces[static_cast<std::size_t>(i)];
      const Piece& pj = pieces[static_cast<std::size_t>(j)];
      bool touch = false;
      if (pi.capsule && pj.capsule) {
        touch = capsules_touch(pi, pi.radius, pj, pj.radius);
      } else {
        const Object3* a = pi.capsule ? pi.env.get() : pi.raw.get();  // a capsule against a finger box
        const Object3* b = pj.capsule ? pj.env.get() : pj.raw.get();
        fcl::CollisionResultd result;
        touch = a->getAABB().overlap(b->getAABB()) && fcl::collide(a, b, query.request, result) > 0;
      }
      if (touch) return make_contact(pi.tag, pi.link, pj.tag, pj.link, robot);
    }
  }
  // Arm against arm (and carried objects against the other arm).
  for (std::size_t x = 0; x < arms.size(); ++x)
    for (std::size_t y = x + 1; y < arms.size(); ++y) {
      const auto& px = w.arms[arms[x].robot];
      const auto& py = w.arms[arms[y].robot];
      for (const Piece& a : px)
        for (const Piece& b : py) {
          if (!a.env->getAABB().overlap(b.env->getAABB())) continue;
          fcl::CollisionResultd result;
          const bool touch = a.capsule && b.capsule ? capsules_touch(a, a.radius_env, b, b.radius_env)
                                                    : fcl::collide(a.env.get(), b.env.get(), query.request, result) > 0;
          if (touch) return make_contact(a.tag, a.link, b.tag, b.link, robot);
        }
    }
  // Everything against the environment, and carried objects against the arms.
  for (const ArmPose& arm : arms)
    for (const Piece& p : w.arms[arm.robot]) {
      if (!between) {
        w.env->collide(p.env.get(), &query, collide_callback);
        if (query.hit)
          return make_contact(p.tag, p.link, query.a == &p.tag ? *query.b : *query.a, 0, robot, w.at_front(query));
      }
      for (Object3* obj : carried) {
        if (between && static_cast<const Tag*>(obj->getUserData())->robot == arm.robot) continue;
        if (!p.env->getAABB().overlap(obj->getAABB())) continue;
        if (allowed_contact(p.tag, *static_cast<const Tag*>(obj->getUserData()), query)) continue;
        fcl::CollisionResultd result;
        if (fcl::collide(p.env.get(), obj, query.request, result) > 0)
          return make_contact(p.tag, p.link, *static_cast<const Tag*>(obj->getUserData()), 0, robot);
      }
    }
  for (Object3* obj : carried) {
    if (between) break;
    w.env->collide(obj, &query, collide_callback);
    if (query.hit) return make_contact(*query.a, 0, *query.b, 0, robot, w.at_front(query));
  }
  // Carried objects against each other.
  for (std::size_t c = 0; c < carried.size(); ++c)
    for (std::size_t d = c + 1; d < carried.size(); ++d) {
      if (!carried[c]->getAABB().overlap(carried[d]->getAABB())) continue;
      fcl::CollisionResultd result;
      if (fcl::collide(carried[c], carried[d], query.request, result) > 0)
        return make_contact(*static_cast<const Tag*>(carried[c]->getUserData()), 0,
                            *static_cast<const Tag*>(carried[d]->getUserData()), 0, robot);
    }
  return Contact{};
}

}  // namespace duet
