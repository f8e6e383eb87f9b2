#include "planners/pipeline/motion_run.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include "core/panda.hpp"
#include "core/random.hpp"
#include "core/tgraph.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/motion/collision_world.hpp"
#include "planners/motion/grasps.hpp"
#include "planners/motion/ik.hpp"
#include "planners/motion/numeric_ik.hpp"
#include "planners/motion/motion_planner.hpp"
#include "planners/sequencing/mmas.hpp"
#include "planners/timing/time_parametrization.hpp"

namespace duet {
namespace {

// What happened when a step was planned.
struct StepOutcome {
  enum Kind { done, pick_failed, failed } kind = done;
  Task task;           // the pick that failed
  int task_index = -1;
  std::string reason;  // for `failed`
  ReplanEntry diagnosis;  // for `pick_failed`
};

// A goal configuration found by IK, with what the search saw.
struct GoalSearch {
  std::optional<JointVector> q;         // the accepted goal
  std::optional<JointVector> approach;  // a place's pre-place configuration (kLiftHeight above)
  int pose = -1;                        // index of the accepted pose
  int solutions = 0;                    // IK solutions inside the limits
  std::map<std::string, int> collisions;
  std::map<int, int> objects;

  void count(const Contact& c) {
    switch (c.kind) {
      case Contact::Kind::object: ++objects[c.object]; break;
      case Contact::Kind::shelf: ++collisions["shelf"]; break;
      case Contact::Kind::other_arm: ++collisions["other_arm"]; break;
      case Contact::Kind::self: ++collisions["self"]; break;
      case Contact::Kind::none: break;
    }
  }
};

// A lift or a lowering is a straight move of the hand: along its joint
// segment the tool centre point stays this close to the vertical line, and
// the hand (with the object) turns by at most this angle.
constexpr double kStraightTolerance = 0.002;  // m
constexpr double kStraightAngle = 0.005;      // rad

class MotionRun {
 public:
  MotionRun(const Scene& scene, const Instance& instance, const RunOptions& options, std::uint64_t seed)
      : scene_(scene),
        instance_(instance),
        options_(options),
        clutter_(instance, scene),
        world_(scene, instance),
        ik_(scene),
        local_ik_(scene, NumericIkOptions{0, 1e-7, 1e-7, 50, 1, panda::kPlanningLimitMargin}),
        planner_(make_motion_planner(world_, options.planner)),
        seeds_(derive_seed(seed, hash_name("motion"))) {
    for (const RobotSetup& r : scene.robots) {
      config_.push_back(r.standby);
      next_slot_.push_back(0);
      flip_.push_back(false);
    }
  }

  // Plans and executes step `s` of the schedule.
  StepOutcome execute(const Sequencer& seq, int s, const AllocationState& state, RunRecord& record) {
    const Step& step = seq.schedule().steps[static_cast<std::size_t>(s)];
    MotionQuery query;
    std::optional<Task> pick;
    int pick_task = -1;
    std::vector<JointVector> goals;
    std::vector<std::pair<int, std::size_t>> placed;  // (robot, slot index) of place actions
    for (const Action& a : step) {
      query.robots.push_back(a.robot);
      query.start.push_back(config_[static_cast<std::size_t>(a.robot - 1)]);
      if (a.kind == ActionKind::pick) {
        pick = Task{a.object, a.robot};
        pick_task = a.task;
      }
    }
    for (const RobotSetup& r : scene_.robots) {
      bool moving = false;
      for (int m : query.robots) moving = moving || m == r.id;
      if (!moving) query.fixed.push_back(ArmPose{r.id, config_[static_cast<std::size_t>(r.id - 1)]});
    }
    const auto pick_failure = [&](std::string cause) {
      StepOutcome out{StepOutcome::pick_failed, *pick, pick_task, "", {}};
      const Object& o = instance_.objects[static_cast<std::size_t>(pick->object)];
      out.diagnosis = ReplanEntry{s, pick->robot, pick->object, o.x, o.y, o.r, std::move(cause), 0, {}, {}};
      return out;
    };
    if (pick && options_.feasible && !options_.feasible(*pick, injected_++)) return pick_failure("injected");
    // Allowed hand contacts: the pick's target, and the object a robot has
    // just released (the retreat of a standby after a place).
    if (pick) query.exempt.push_back(Exemption{pick->robot, pick->object});
    for (const Action& a : step)
      if (a.kind == ActionKind::standby_empty) query.exempt.push_back(Exemption{a.robot, a.object});
    // Goals, one action at a time, each checked against the arms already
    // placed.  A carrying standby starts with a straight lift off the floor,
    // a place ends with a straight lowering onto the slot (DESIGN §8); at
    // its goal a placed object rests on its table, which it may touch.
    std::vector<ArmPose> placed_arms = query.fixed;
    std::vector<Exemption> at_goals = query.exempt;
    for (int robot : query.robots) at_goals.push_back(Exemption{robot, Exemption::kSupport});
    std::vector<JointVector> lifted = query.start, lowered_from;  // per moving robot
    bool lifts = false, lowers = false;
    for (std::size_t k = 0; k < step.size(); ++k) {
      const Action& a = step[k];
      const auto r = static_cast<std::size_t>(a.robot - 1);
      const JointVector& current = config_[r];
      std::optional<JointVector> goal, approach;
      switch (a.kind) {
        case ActionKind::pick: {
          const auto from = clutter_.approach_from(a.robot, a.object, state.removed, state.failed_of(a.robot));
          const Object& o = instance_.objects[static_cast<std::size_t>(a.object)];
          const auto poses = grasp_candidates(scene_, o, from.value_or(scene_.robot(a.robot).node));
          const GoalSearch found = search(a.robot, poses, current, placed_arms, at_goals, false);
          if (!found.q) {
            StepOutcome out = pick_failure(found.solutions == 0 ? "unreachable" : "collision");
            out.diagnosis.solutions = found.solutions;
            out.diagnosis.collisions = found.collisions;
            out.diagnosis.objects = found.objects;
            return out;
          }
          goal = found.q;
          flip_[r] = flipped(poses[static_cast<std::size_t>(found.pose)]);
          break;
        }
        case ActionKind::standby_carrying: {
          goal = scene_.robot(a.robot).standby;
          // The object leaves the floor straight up before anything else moves.
          std::vector<Exemption> exempt = query.exempt;
          exempt.push_back(Exemption{a.robot, Exemption::kSupport});
          std::vector<ArmPose> others;  // during the lift every other arm is where it starts
          for (const RobotSetup& o : scene_.robots)
            if (o.id != a.robot) others.push_back(ArmPose{o.id, config_[static_cast<std::size_t>(o.id - 1)]});
          const auto up = straight_move(a.robot, current, kLiftHeight, others, exempt);
          if (!up) return StepOutcome{StepOutcome::failed, {}, -1, "no lift for robot " + std::to_string(a.robot) + " in step " + std::to_string(s), {}};
          lifted[k] = *up;
          lifts = true;
          break;
        }
        case ActionKind::standby_empty:
          goal = scene_.robot(a.robot).standby;
          break;
        case ActionKind::place: {
          const auto& slots = scene_.robot(a.robot).place_slots;
          for (std::size_t slot = next_slot_[r]; slot < slots.size() && !goal; ++slot) {
            const auto poses = place_candidates(scene_, a.robot, slots[slot], flip_[r]);
            const GoalSearch found = search(a.robot, poses, current, placed_arms, at_goals, true);
            if (found.q) {
              goal = found.q;
              approach = found.approach;
              placed.push_back({a.robot, slot});
            }
          }
          if (!goal) return StepOutcome{StepOutcome::failed, {}, -1, "no place slot reachable for robot " + std::to_string(a.robot), {}};
          lowers = true;
          break;
        }
      }
      goals.push_back(*goal);
      lowered_from.push_back(approach.value_or(*goal));
      placed_arms.push_back(ArmPose{a.robot, *goal});
    }
    // The path: lifts, then RRTConnect between the lifted starts and the
    // pre-place goals, then the lowerings.
    MotionQuery main = query;
    main.start = lifted;
    main.goal = lowered_from;
    main.seed = derive_seed(seeds_, static_cast<std::uint64_t>(record.motion_queries));
    ++record.motion_queries;
    MotionResult result = planner_->plan(main);
    if (!result.success) {
      if (pick) return pick_failure("no_path");
      return StepOutcome{StepOutcome::failed, {}, -1, "no motion for step " + std::to_string(s) + " (" + result.failure + ")", {}};
    }
    if (options_.verify_motions)
      for (std::size_t i = 0; i + 1 < result.path.waypoints.size(); ++i)
        if (!planner_->segment_valid(main, result.path.waypoints[i], result.path.waypoints[i + 1],
                                     options_.planner.resolution_m / 4))
          ++record.verification_failures;
    // The lifts and lowerings of all moving arms together, re-checked with
    // every arm where it is then (each goal was found against earlier ones only).
    const std::vector<double> start_all = concat(query.start), lifted_all = concat(lifted);
    const std::vector<double> approach_all = concat(lowered_from), goal_all = concat(goals);
    MotionQuery support = main;  // a carried object may touch the floor it leaves, the table it is set on
    support.exempt = at_goals;
    if ((lifts && !planner_->segment_valid(support, start_all, lifted_all, options_.planner.resolution_m)) ||
        (lowers && !planner_->segment_valid(support, approach_all, goal_all, options_.planner.resolution_m)))
      return StepOutcome{StepOutcome::failed, {}, -1, "no motion for step " + std::to_string(s) + " (lift or lowering blocked)", {}};
    // Timing (DESIGN §8): the step lasts its motion plus the gripper's actuation.
    const auto timing_start = std::chrono::steady_clock::now();
    const TimingResult timing = time_step(main, result, lifts ? &start_all : nullptr, lowers ? &goal_all : nullptr);
    record.timing_time_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - timing_start).count();
    if (lifts) result.path.waypoints.insert(result.path.waypoints.begin(), start_all);
    if (lowers) result.path.waypoints.push_back(goal_all);
    double gripper = 0.0;
    for (const Action& a : step) {
      if (a.kind == ActionKind::pick) gripper = std::max(gripper, scene_.gripper.close_s);
      if (a.kind == ActionKind::place) gripper = std::max(gripper, scene_.gripper.open_s);
    }
    record.step_durations_s.push_back(timing.duration_s + gripper);
    trapezoid_total_ += timing.trapezoid_s + gripper;
    if (options_.keep_motions) record.motions.push_back(describe(step, result, timing, gripper, placed));
    // Execute: the arms are at their goals; grasps and releases take effect.
    for (std::size_t k = 0; k < step.size(); ++k) {
      const Action& a = step[k];
      config_[static_cast<std::size_t>(a.robot - 1)] = goals[k];
      if (a.kind == ActionKind::pick) world_.grasp(a.robot, a.object, goals[k]);
      if (a.kind == ActionKind::place) world_.release(a.robot, goals[k]);
    }
    for (const auto& [robot, slot] : placed) next_slot_[static_cast<std::size_t>(robot - 1)] = slot + 1;
    return StepOutcome{};
  }

 private:
  static std::vector<double> concat(const std::vector<JointVector>& qs) {
    std::vector<double> v;
    for (const JointVector& q : qs) v.insert(v.end(), q.begin(), q.end());
    return v;
  }

  // The arms of `placed` with `robot` at q.
  static std::vector<ArmPose> with(const std::vector<ArmPose>& placed, int robot, const JointVector& q) {
    std::vector<ArmPose> arms = placed;
    arms.push_back(ArmPose{robot, q});
    return arms;
  }

  // A straight vertical move of robot's hand by dz from q: a configuration
  // whose joint segment from q keeps the tool centre point within
  // kStraightTolerance of the vertical line and turns the hand by at most
  // kStraightAngle (checked at seven inner points), and that is
  // collision-free with the placed arms.  First the local (numerical)
  // solution seeded at q, which follows the arm's branch continuously; then
  // the closed-form solutions, nearest first (near the edge of a q7 branch the
  // nearest closed-form solution may lie on another branch).
  std::optional<JointVector> straight_move(int robot, const JointVector& q, double dz, const std::vector<ArmPose>& placed,
                                           const std::vector<Exemption>& exempt) const {
    const Eigen::Isometry3d target = raised(world_.tcp_in_world(robot, q), dz);
    MotionQuery segment;
    segment.robots = {robot};
    segment.fixed = placed;
    segment.exempt = exempt;
    const Eigen::Isometry3d from = world_.tcp_in_world(robot, q);
    const auto straight = [&](const JointVector& to) {
      for (int k = 1; k < 8; ++k) {
        JointVector mid;
        for (std::size_t j = 0; j < 7; ++j) mid[j] = q[j] + (to[j] - q[j]) * k / 8.0;
        const Eigen::Isometry3d t = world_.tcp_in_world(robot, mid);
        const Eigen::Vector3d p = t.translation();
        if (std::hypot(p.x() - from.translation().x(), p.y() - from.translation().y()) > kStraightTolerance ||
            Eigen::AngleAxisd(from.linear().transpose() * t.linear()).angle() > kStraightAngle)
          return false;
      }
      return true;
    };
    const auto accept = [&](const JointVector& c) {
      const std::vector<double> a(q.begin(), q.end()), b(c.begin(), c.end());
      return straight(c) && planner_->segment_valid(segment, a, b, options_.planner.resolution_m);
    };
    if (const auto local = local_ik_.solve_from(robot, target, q); local && accept(*local)) return local;
    // The closed-form sweep only when the local solve did not do.
    for (const IkSolution& s : ik_.solutions(robot, std::span(&target, 1), q))
      if (accept(s.q)) return s.q;
    return std::nullopt;
  }

  // The nearest IK solution for any of `poses` that is clear of the placed
  // arms; for a place (`lowered`), also with a pre-place configuration
  // kLiftHeight above it from which the lowering is collision-free.
  GoalSearch search(int robot, const std::vector<Eigen::Isometry3d>& poses, const JointVector& current,
                    const std::vector<ArmPose>& placed, const std::vector<Exemption>& exempt, bool lowered) const {
    GoalSearch out;
    const std::vector<IkSolution> solutions = ik_.solutions(robot, poses, current);
    out.solutions = static_cast<int>(solutions.size());
    for (const IkSolution& s : solutions) {
      const Contact c = world_.contact(with(placed, robot, s.q), exempt);
      if (c) {
        out.count(c);
        continue;
      }
      if (lowered) {
        const auto above = straight_move(robot, s.q, kLiftHeight, placed, exempt);
        if (!above) continue;
        out.approach = above;
      }
      out.q = s.q;
      out.pose = s.pose;
      return out;
    }
    return out;
  }

  // Times the planned path, with the straight lift from `lift_from` before
  // it and the straight lowering to `lower_to` after it (each rest to rest).
  TimingResult time_step(const MotionQuery& query, const MotionResult& result, const std::vector<double>* lift_from,
                         const std::vector<double>* lower_to) const {
    const std::size_t arms = query.robots.size();
    const PathLimits limits = path_limits(scene_.limits, arms);
    const auto displacement = [arms](const double* dq) {
      double d = 0.0;
      for (std::size_t k = 0; k < arms; ++k) d = std::max(d, displacement_bound(dq + 7 * k));
      return d;
    };
    TimingOptions options;
    options.check_resolution_m = options_.planner.resolution_m;
    TimingResult t = time_parametrize(result.path.waypoints, limits, planner_->state_check(query), displacement, options);
    std::vector<std::shared_ptr<const TimedPath>> pieces;
    const auto straight = [&](const std::vector<double>& a, const std::vector<double>& b) {
      auto piece = stop_and_go({a, b}, limits);
      t.duration_s += piece->duration();
      t.trapezoid_s += piece->duration();
      pieces.push_back(std::move(piece));
    };
    if (lift_from) straight(*lift_from, result.path.waypoints.front());
    pieces.push_back(t.trajectory);
    if (lower_to) straight(result.path.waypoints.back(), *lower_to);
    t.trajectory = chain(std::move(pieces));
    return t;
  }

  StepMotion describe(const Step& step, const MotionResult& result, const TimingResult& timing, double gripper,
                      const std::vector<std::pair<int, std::size_t>>& placed) const {
    StepMotion m;
    m.actions = step;
    for (const Action& a : step) {
      int slot = -1;
      if (a.kind == ActionKind::place)
        for (const auto& [robot, k] : placed)
          if (robot == a.robot) slot = static_cast<int>(k);
      m.slots.push_back(slot);
    }
    for (int o = 0; o < instance_.object_count(); ++o) {
      bool out = present_removed_.contains(o);
      for (const RobotSetup& r : scene_.robots) out = out || world_.carried_by(r.id) == o;
      if (!out) m.present.push_back(o);
    }
    for (const RobotSetup& r : scene_.robots) m.carrying.push_back(world_.carried_by(r.id));
    // Samples at most 10 ms apart: [t, every robot's joints]; the moving ones
    // from the timed trajectory, the others fixed; the gripper's actuation at the end holds still.
    m.duration_s = timing.duration_s + gripper;
    const double motion = timing.duration_s;
    const int count = std::max(1, static_cast<int>(std::ceil(motion / kSampleStep)));
    std::vector<double> q(7 * result.path.robots.size());
    for (int k = 0; k <= count; ++k) {
      const double t = motion * k / count;
      timing.trajectory->sample(t, q.data(), nullptr, nullptr);
      std::vector<double> sample{t};
      for (const RobotSetup& r : scene_.robots) {
        std::size_t moving = result.path.robots.size();
        for (std::size_t i = 0; i < result.path.robots.size(); ++i)
          if (result.path.robots[i] == r.id) moving = i;
        for (std::size_t j = 0; j < 7; ++j)
          sample.push_back(moving < result.path.robots.size() ? q[7 * moving + j] : config_[static_cast<std::size_t>(r.id - 1)][j]);
      }
      m.samples.push_back(std::move(sample));
    }
    return m;
  }

 public:
  ObjectSet present_removed_;  // objects that left the shelf (placed outside or retrieved)

 private:
  const Scene& scene_;
  const Instance& instance_;
  const RunOptions& options_;
  Clutter clutter_;
  CollisionWorld world_;
  IkSolver ik_;
  NumericIkSolver local_ik_;  // local solves for straight lifts and lowerings
  std::unique_ptr<const MotionPlanner> planner_;
  std::uint64_t seeds_;
  std::vector<JointVector> config_;
  std::vector<std::size_t> next_slot_;
  std::vector<bool> flip_;  // per robot: the roll of its last grasp, kept to the place
  int injected_ = 0;

 public:
  double trapezoid_total_ = 0.0;
  static constexpr double kSampleStep = 0.01;  // s, trajectory export
};

}  // namespace

RunRecord run_with_motion(const Scene& scene, const Instance& instance, const std::string& method,
                          const RunOptions& options) {
  const AllocatorInfo& info = allocator_or_throw(method);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  RunRecord record = empty_record(instance, method);
  record.motion = true;
  const std::uint64_t seed = run_seed(instance, method);
  const Clutter clutter(instance, scene);
  const std::unique_ptr<Allocator> allocator = info.create(seed, allocator_parameters(info));
  MotionRun run(scene, instance, options, seed);
  AllocationState state;
  state.clutter = &clutter;
  state.failed.assign(static_cast<std::size_t>(scene.robot_count()), ObjectSet{});
  Sequencer seq;
  int executed = 0;  // steps planned and executed
  bool retrieved = false;

  while (record.failure.empty()) {
    if (elapsed() > options.time_limit_s) {
      record.failure = "time limit";
      break;
    }
    const bool target_decided = !seq.tasks().empty() && seq.tasks().back().object == clutter.target();
    if (!target_decided) {
      const auto task_start = std::chrono::steady_clock::now();
      const std::vector<Task> tasks = next_tasks(*allocator, state, record);
      for (const Task& t : tasks) seq.add(t);
      record.task_planning_time_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - task_start).count();
      if (tasks.empty()) break;
    }
    const bool all_decided = seq.tasks().back().object == clutter.target();
    const int upto = all_decided ? static_cast<int>(seq.schedule().steps.size()) : seq.final_steps();
    bool replan = false;
    while (executed < upto && record.failure.empty()) {
      if (elapsed() > options.time_limit_s) {
        record.failure = "time limit";
        break;
      }
      const auto step_start = std::chrono::steady_clock::now();
      const double timing_before = record.timing_time_s;
      const StepOutcome out = run.execute(seq, executed, state, record);
      record.motion_planning_time_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - step_start).count() -
                                       (record.timing_time_s - timing_before);
      if (out.kind == StepOutcome::failed) {
        record.failure = out.reason;
        break;
      }
      if (out.kind == StepOutcome::pick_failed) {
        state.failed[static_cast<std::size_t>(out.task.robot - 1)].insert(out.task.object);
        ++record.replans;
        ++record.replan_causes[out.diagnosis.cause];
        record.replan_log.push_back(out.diagnosis);
        state.replanning = true;
        while (static_cast<int>(seq.tasks().size()) > out.task_index) seq.remove_last();
        if (record.replans > options.max_replans) record.failure = "replan limit";
        replan = true;
        break;
      }
      // The carrying standby takes the object out of the clutter (DESIGN §7).
      for (const Action& a : seq.schedule().steps[static_cast<std::size_t>(executed)]) {
        if (a.kind != ActionKind::standby_carrying) continue;
        state.removed.insert(a.object);
        run.present_removed_.insert(a.object);
        state.last_robot = a.robot;
        ++state.tasks_done;
        record.sequence.push_back(Task{a.object, a.robot});
        if (a.object == clutter.target()) retrieved = true;
      }
      ++executed;
      seq.set_floor(executed);
    }
    if (!record.failure.empty()) break;
    if (replan) continue;
    if (all_decided && executed == static_cast<int>(seq.schedule().steps.size())) {
      record.success = retrieved;
      if (!retrieved) record.failure = "target not retrieved";
      break;
    }
  }
  // The record's schedule is what was executed.
  record.schedule.steps.assign(seq.schedule().steps.begin(),
                               seq.schedule().steps.begin() + std::min<std::ptrdiff_t>(executed, static_cast<std::ptrdiff_t>(seq.schedule().steps.size())));
  if (record.success) {  // the makespan: the sum of the executed steps' durations (DESIGN §9)
    double makespan = 0.0;
    for (double d : record.step_durations_s) makespan += d;
    record.makespan_s = makespan;
    record.makespan_trapezoid_s = run.trapezoid_total_;
  }
  finish_record(record, elapsed(), options.time_limit_s);
  return record;
}

}  // namespace duet
