// Robots and their arms, for M robots (DESIGN §1): ids 1..M (paper §III),
// containers indexed by id, and the stacked configuration of several arms.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "core/scene.hpp"

namespace duet {

/// A robot's id, 1..M in a scene (paper §III); 0 means none (ℓ before any task).
using RobotId = int;

/// One T per robot, indexed by robot id: no `robot - 1` at the call sites.
template <class T>
class PerRobot {
 public:
  PerRobot() = default;
  PerRobot(int robots, const T& value) : items_(static_cast<std::size_t>(robots), value) {}

  void assign(int robots, const T& value) { items_.assign(static_cast<std::size_t>(robots), value); }
  void push_back(T value) { items_.push_back(std::move(value)); }
  int size() const { return static_cast<int>(items_.size()); }

  T& operator[](RobotId robot) { return items_.at(index(robot)); }
  const T& operator[](RobotId robot) const { return items_.at(index(robot)); }

  // In robot order.
  auto begin() { return items_.begin(); }
  auto end() { return items_.end(); }
  auto begin() const { return items_.begin(); }
  auto end() const { return items_.end(); }
  const std::vector<T>& in_robot_order() const { return items_; }

  friend bool operator==(const PerRobot&, const PerRobot&) = default;

 private:
  static std::size_t index(RobotId robot) { return static_cast<std::size_t>(robot - 1); }
  std::vector<T> items_;
};

/// The configurations of several arms, one after another (kJoints each, in
/// the robot order of a query): what motion planners, paths, timing and the
/// trajectory export move through.
using StackedConfig = std::vector<double>;

/// How many arms a stacked configuration holds.
inline std::size_t arm_count(std::span<const double> stacked) { return stacked.size() / kJoints; }
/// Arm k's joints in a stacked configuration (or a stacked joint difference).
inline std::span<const double, kJoints> arm_span(std::span<const double> stacked, std::size_t k) {
  return stacked.subspan(k * kJoints).first<kJoints>();
}
/// The arms' configurations stacked in order.
inline StackedConfig stack(std::span<const JointVector> arms) {
  StackedConfig v;
  v.reserve(arms.size() * kJoints);
  for (const JointVector& q : arms) v.insert(v.end(), q.begin(), q.end());
  return v;
}

}  // namespace duet
