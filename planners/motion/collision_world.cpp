#include "planners/motion/collision_world.hpp"

#include "core/robots.hpp"

#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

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
};

// A body piece of an arm: geometry, its pose in its link frame, and its tags.
struct Piece {
  int link = 0;                 // index into panda::link_frames
  Eigen::Isometry3d local;      // piece pose in the link frame
  bool capsule = false;         // capsules also keep their segment for the closed-form test
  Eigen::Vector3d a, b;         // segment in the link frame
  double radius = 0.0, radius_env = 0.0;
  mutable Eigen::Vector3d wa, wb;  // segment in the world, set by each check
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

// What the arm of `robot` touched, seen from it.
Contact make_contact(const Tag& a, int link_a, const Tag& b, int link_b, int robot) {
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

bool collide_callback(Object3* o1, Object3* o2, void* data) {
  auto* q = static_cast<Query*>(data);
  const Tag& a = *static_cast<const Tag*>(o1->getUserData());
  const Tag& b = *static_cast<const Tag*>(o2->getUserData());
  if (allowed_contact(a, b, *q)) return false;
  fcl::CollisionResultd result;
  if (fcl::collide(o1, o2, q->request, result) > 0) {
    q->hit = true;
    q->a = &a;
    q->b = &b;
    return true;  // stop
  }
  return false;
}

}  // namespace

struct CollisionWorld::Impl {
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
  std::vector<Tag> shelf_tags;
  double min_upright_cos = -2.0;  // cos of carried_tilt_max_deg; below -1: no bound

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
      p.tag = Tag{Kind::hand, r.id, -1};
      const Eigen::Vector3d grown = b.size + Eigen::Vector3d::Constant(2 * margins.hand);
      p.env = std::make_unique<Object3>(std::make_shared<fcl::Boxd>(grown));
      p.raw = std::make_unique<Object3>(std::make_shared<fcl::Boxd>(b.size));
      pieces.push_back(std::move(p));
    }
    w.arms.push_back(std::move(pieces));
  }
  for (auto& pieces : w.arms)
    for (Piece& p : pieces) {
      p.env->setUserData(&p.tag);
      p.raw->setUserData(&p.tag);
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
  if (changed) w.env->update();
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

bool CollisionWorld::valid(std::span<const ArmPose> arms, std::span<const Exemption> exempt) const {
  return !contact(arms, exempt);
}

Contact CollisionWorld::contact(std::span<const ArmPose> arms, std::span<const Exemption> exempt) const {
  const Impl& w = *impl_;
  const int robot = arms.empty() ? 0 : arms.back().robot;
  Query query;
  query.exempt = exempt;
  // Place every piece of every arm (and its carried object) in the world.
  std::vector<Object3*> carried;
  for (const ArmPose& arm : arms) {
    const auto frames = panda::link_frames(arm.q.data());
    for (const Piece& p : w.arms[arm.robot]) {
      const Eigen::Isometry3d link = w.bases[arm.robot] * frames[static_cast<std::size_t>(p.link)];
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
      const Eigen::Isometry3d pose = w.bases[arm.robot] * frames[10] * w.grasp[arm.robot];
      // Upright within the bound: the cylinder's axis (its z) against the world's vertical.
      if (pose.linear()(2, 2) < w.min_upright_cos) return tilted(object, arm.robot, pose.linear()(2, 2));
      obj->setTransform(pose);
      obj->computeAABB();
      carried.push_back(obj);
    }
  }
  // Self-collision: raw capsules of non-adjacent links.
  for (const ArmPose& arm : arms) {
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
      w.env->collide(p.env.get(), &query, collide_callback);
      if (query.hit) return make_contact(p.tag, p.link, query.a == &p.tag ? *query.b : *query.a, 0, robot);
      for (Object3* obj : carried) {
        if (!p.env->getAABB().overlap(obj->getAABB())) continue;
        if (allowed_contact(p.tag, *static_cast<const Tag*>(obj->getUserData()), query)) continue;
        fcl::CollisionResultd result;
        if (fcl::collide(p.env.get(), obj, query.request, result) > 0)
          return make_contact(p.tag, p.link, *static_cast<const Tag*>(obj->getUserData()), 0, robot);
      }
    }
  for (Object3* obj : carried) {
    w.env->collide(obj, &query, collide_callback);
    if (query.hit) return make_contact(*query.a, 0, *query.b, 0, robot);
  }
  return Contact{};
}

}  // namespace duet
