#include "core/panda.hpp"

#include "core/trig.hpp"

namespace duet::panda {
namespace {

constexpr int kHand = 9;  // link_frames index of the hand frame

Capsule along(int link, Eigen::Vector3d centre, Eigen::Vector3d axis, double radius, double length) {
  return Capsule{link, centre - axis * (length / 2), centre + axis * (length / 2), radius};
}

}  // namespace

bool within_limits(const JointVector& q) {
  for (std::size_t i = 0; i < q.size(); ++i)
    if (!(q[i] >= kLower[i] && q[i] <= kUpper[i])) return false;
  return true;
}

Eigen::Isometry3d base_in_world(const RobotSetup& robot) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(robot.base.x, robot.base.y, robot.base.z));
  t.rotate(Eigen::AngleAxisd(robot.base_yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

void world_link_frames(const Eigen::Isometry3d& base, const double* q, std::array<Eigen::Isometry3d, 11>& out) {
  out[0] = base;
  for (std::size_t i = 0; i < 7; ++i) {
    const DhRow& row = kDh[i];
    const Eigen::Isometry3d& prev = out[i];
    const auto p = prev.linear();
    // The columns of prev * RotX(alpha): x stays; y and z turn by alpha.
    Eigen::Vector3d y, z;
    if (row.alpha == 0.0) {
      y = p.col(1);
      z = p.col(2);
    } else if (row.alpha > 0.0) {  // +pi/2
      y = p.col(2);
      z = -p.col(1);
    } else {  // -pi/2
      y = -p.col(2);
      z = p.col(1);
    }
    const Eigen::Vector3d x = p.col(0);
    // Then TransX(a) RotZ(q) TransZ(d).
    double s = 0.0, c = 0.0;
    sin_cos(q[i], s, c);
    Eigen::Isometry3d& next = out[i + 1];
    next.linear().col(0) = c * x + s * y;
    next.linear().col(1) = c * y - s * x;
    next.linear().col(2) = z;
    next.translation() = prev.translation() + row.a * x + row.d * z;
    next.makeAffine();
  }
  tool_frames(out);
}

const std::vector<Capsule>& capsules() {
  // docs/panda.md, "Collision capsules" (franka_ros self-collision model).
  static const std::vector<Capsule> list = [] {
    const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(M_PI / 4, z).toRotationMatrix();  // link7's frame turned pi/4
    return std::vector<Capsule>{
        along(0, {-0.075, 0, 0.06}, x, 0.06, 0.03),
        along(1, {0, 0, -0.1915}, z, 0.06, 0.283),
        along(2, {0, 0, 0}, z, 0.06, 0.12),
        along(3, {0, 0, -0.145}, z, 0.06, 0.15),
        along(4, {0, 0, 0}, z, 0.06, 0.12),
        along(5, {0, 0, -0.26}, z, 0.06, 0.10),
        along(5, {0, 0.08, -0.13}, z, 0.025, 0.14),
        along(6, {0, 0, -0.03}, z, 0.05, 0.08),
        along(7, turn * Eigen::Vector3d(0, 0, 0.01), turn * z, 0.04, 0.14),
        along(7, turn * Eigen::Vector3d(0.06, 0, 0.082), turn * x, 0.03, 0.01),
        along(kHand, {0, 0, 0.04}, y, 0.04, 0.10),
        along(kHand, {0, 0, 0.10}, y, 0.02, 0.10),
    };
  }();
  return list;
}

const std::vector<Box>& finger_boxes() {
  // Fingertips about 18 x 15 x 19 mm, open 0.08 m apart along the hand's y,
  // centred on the tool centre point's height (panda.md).
  static const std::vector<Box> list{
      Box{kHand, {0, +(kMaxOpening / 2 + 0.0075), kTcpZ}, {2 * kPadHalfHeight, 0.015, 2 * kPadHalfDepth}},
      Box{kHand, {0, -(kMaxOpening / 2 + 0.0075), kTcpZ}, {2 * kPadHalfHeight, 0.015, 2 * kPadHalfDepth}},
  };
  return list;
}

namespace {
int body(int link) { return link == kHand ? 8 : link; }  // the hand sits on the flange
}  // namespace

bool adjacent_links(int i, int j) {
  const int d = body(i) - body(j);
  return d >= -1 && d <= 1;
}

bool self_collision_pair(int i, int j) {
  const int d = body(i) - body(j);
  return d >= 3 || d <= -3;
}

}  // namespace duet::panda
