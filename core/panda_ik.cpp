#include "core/panda_ik.hpp"

#include <cmath>

#include "core/panda.hpp"

namespace duet::panda {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

double wrap(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a <= -M_PI) a += 2 * M_PI;
  return a;
}

// DH offsets by name (core/panda.hpp, kDh).
const double kD1 = kDh[0].d;   // base to shoulder
const double kD3 = kDh[2].d;   // shoulder to O3 along z3
const double kA4 = kDh[3].a;   // O3 to the elbow O4 along x3
const double kA5 = kDh[4].a;   // elbow offset along x4 (negative)
const double kD5 = kDh[4].d;   // forearm along z5
const double kA7 = kDh[6].a;   // wrist offset along x6

// Solves p cos(x) + q sin(x) = r: up to two x.
int trig_roots(double p, double q, double r, double out[2]) {
  const double rho = std::hypot(p, q);
  if (rho < 1e-12 || std::abs(r) > rho * (1 + 1e-12)) return 0;
  const double base = std::atan2(q, p);
  const double spread = std::acos(std::clamp(r / rho, -1.0, 1.0));
  out[0] = base + spread;
  out[1] = base - spread;
  return spread < 1e-12 ? 1 : 2;
}

}  // namespace

Eigen::Isometry3d flange_from_tcp(const Eigen::Isometry3d& tcp) {
  // The TCP is the hand frame moved kTcpZ along z; the hand is the flange
  // turned kHandYaw about z.
  Eigen::Isometry3d f = tcp;
  f.translation() = tcp.translation() - tcp.linear().col(2) * kTcpZ;
  f.linear() = tcp.linear() * Eigen::AngleAxisd(-kHandYaw, Vector3d::UnitZ()).toRotationMatrix();
  return f;
}

std::vector<JointVector> ik_closed_form(const Eigen::Isometry3d& tcp, double q7, double q1_hint) {
  std::vector<JointVector> out;
  const Eigen::Isometry3d flange = flange_from_tcp(tcp);
  const Vector3d x7 = flange.linear().col(0), y7 = flange.linear().col(1), z7 = flange.linear().col(2);
  const Vector3d o7 = flange.translation() - z7 * kFlangeD;
  // Frame 7 is frame 6 turned by RotX(pi/2) TransX(a7) RotZ(q7): so y6 = -z7,
  // x7 = c7 x6 + s7 z6 and y7 = -s7 x6 + c7 z6.
  const double c7 = std::cos(q7), s7 = std::sin(q7);
  const Vector3d x6 = c7 * x7 - s7 * y7;
  const Vector3d z6 = s7 * x7 + c7 * y7;
  const Vector3d w = o7 - kA7 * x6;  // wrist centre: origin of frames 5 and 6
  const Vector3d s(0, 0, kD1);       // shoulder: origin of frames 1 and 2
  const Vector3d sw = w - s;
  const double lsw = sw.norm();
  if (lsw < 1e-9) return out;

  // The triangle in joint 4's plane, in frame 4's (x, y): O4 at the origin,
  // W at (a5, d5), S at RotZ(-q4) (-a4, -d3).  |SW|^2 = |S|^2 + |W|^2 - 2 S.W,
  // with S = (-a4 c4 - d3 s4, a4 s4 - d3 c4), so S.W = a c4 - b s4.
  const Vector2d w4(kA5, kD5);
  const double ls2 = kA4 * kA4 + kD3 * kD3;
  const double a = -kA4 * kA5 - kD3 * kD5;  // S.W = a c4 + b s4
  const double b = kD3 * kA5 - kA4 * kD5;
  double q4s[2];
  const int n4 = trig_roots(a, -b, (ls2 + w4.squaredNorm() - lsw * lsw) / 2, q4s);

  // A basis normal to SW for the swivel.
  const Vector3d u3 = sw / lsw;
  const Vector3d helper = std::abs(u3.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX();
  const Vector3d n1 = u3.cross(helper).normalized();
  const Vector3d n2 = u3.cross(n1);

  for (int i4 = 0; i4 < n4; ++i4) {
    const double q4 = wrap(q4s[i4]);
    const double c4 = std::cos(q4), s4 = std::sin(q4);
    const Vector2d s4v(-kA4 * c4 - kD3 * s4, kA4 * s4 - kD3 * c4);
    const Vector2d u2 = (w4 - s4v).normalized();
    // z5 = y4 = u2.y u + u2.x v must be normal to z6.
    double psis[2];
    const int npsi = trig_roots(u2.x() * n1.dot(z6), u2.x() * n2.dot(z6), -u2.y() * u3.dot(z6), psis);
    for (int ip = 0; ip < npsi; ++ip) {
      const Vector3d v3 = std::cos(psis[ip]) * n1 + std::sin(psis[ip]) * n2;
      const Vector3d x4 = u2.x() * u3 - u2.y() * v3;
      const Vector3d y4 = u2.y() * u3 + u2.x() * v3;
      const Vector3d z4 = x4.cross(y4);
      // Frame 3 from frame 4: x3 = c4 x4 - s4 y4, z3 = s4 x4 + c4 y4.
      const Vector3d x3 = c4 * x4 - s4 * y4;
      const Vector3d z3 = s4 * x4 + c4 * y4;
      // z3 = (s2 c1, s2 s1, c2).
      const double rxy = std::hypot(z3.x(), z3.y());
      double q1s[2], q2s[2];
      int nsh = 0;
      if (rxy < 1e-9) {
        q1s[0] = q1_hint;
        q2s[0] = 0.0;
        nsh = 1;
      } else {
        const double q2 = std::atan2(rxy, z3.z());
        q1s[0] = std::atan2(z3.y(), z3.x());
        q2s[0] = q2;
        q1s[1] = wrap(q1s[0] + M_PI);
        q2s[1] = -q2;
        nsh = 2;
      }
      // Wrist: z6 = s5 x4 + c5 z4; x6 = c6 x5 + s6 z5 with x5 = c5 x4 - s5 z4, z5 = y4.
      const double q5 = std::atan2(z6.dot(x4), z6.dot(z4));
      const Vector3d x5 = std::cos(q5) * x4 - std::sin(q5) * z4;
      const double q6 = std::atan2(x6.dot(y4), x6.dot(x5));
      for (int k = 0; k < nsh; ++k) {
        const double c1 = std::cos(q1s[k]), s1 = std::sin(q1s[k]);
        const double c2 = std::cos(q2s[k]), s2 = std::sin(q2s[k]);
        const Vector3d x1(c1, s1, 0), y1(-s1, c1, 0), z1(0, 0, 1);
        const Vector3d x2 = c2 * x1 - s2 * z1;  // z2 = y1
        // x3 = c3 x2 + s3 z2.
        const double q3 = std::atan2(x3.dot(y1), x3.dot(x2));
        // q6's range, [-0.0175, 3.7525], reaches beyond pi.
        double q6r = wrap(q6);
        if (q6r < kLower[5]) q6r += 2 * M_PI;
        out.push_back(JointVector{wrap(q1s[k]), wrap(q2s[k]), wrap(q3), q4, wrap(q5), q6r, q7});
      }
    }
  }
  return out;
}

}  // namespace duet::panda
