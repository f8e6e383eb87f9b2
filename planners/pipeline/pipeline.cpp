#include "planners/pipeline/pipeline.hpp"

#include <chrono>
#include <stdexcept>

#include "core/random.hpp"
#include "core/tgraph.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/pipeline/motion_executor.hpp"
#include "planners/pipeline/task_executor.hpp"

namespace duet {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

std::uint64_t run_seed(const Instance& instance, const std::string& method) {
  return derive_seed(instance.seed, hash_name(method));
}

const AllocatorInfo& allocator_or_throw(const std::string& method) {
  const AllocatorInfo* info = find_allocator(method);
  if (!info) throw std::invalid_argument("unknown method \"" + method + "\" (known: " + allocator_names() + ")");
  return *info;
}

std::unique_ptr<Executor> make_executor(const Scene& scene, const Instance& instance, const RunOptions& options,
                                        std::uint64_t seed) {
  if (options.motion == MotionMode::planned) return std::make_unique<MotionExecutor>(scene, instance, options, seed);
  return std::make_unique<TaskExecutor>(instance, options.feasible);
}

RunRecord run_pipeline(const Scene& scene, const Instance& instance, const std::string& method,
                       const RunOptions& options) {
  const AllocatorInfo& info = allocator_or_throw(method);
  const auto start = Clock::now();
  RunRecord record;
  record.instance = instance.id;
  record.objects = instance.object_count();
  record.method = method;
  record.motion = options.motion;
  record.coordinated = options.motion == MotionMode::planned && scene.coordination == Coordination::coordinated;

  const std::uint64_t seed = run_seed(instance, method);
  const Clutter clutter(instance, scene);
  const auto given = options.method_parameters.find(method);
  const std::unique_ptr<Allocator> allocator =
      info.create(seed, given != options.method_parameters.end() ? given->second : allocator_parameters(info));
  const std::unique_ptr<Executor> executor = make_executor(scene, instance, options, seed);
  AllocationState state;
  state.clutter = &clutter;
  state.scene = &scene;
  state.instance = &instance;
  state.failed.assign(scene.robot_count(), ObjectSet{});
  std::vector<Task> decided;  // the allocator's tasks not given up by a replan
  bool retrieved = false;
  double trapezoid = 0.0;  // the executed steps with the stop-and-go baseline
  const auto target_decided = [&] { return !decided.empty() && decided.back().object == clutter.target(); };
  const auto over_time = [&] {
    if (seconds_since(start) <= options.time_limit_s) return false;
    record.failure = RunFailure{Failure::time_limit, ""};
    return true;
  };

  while (!record.failure && !over_time()) {
    // Decide (MMTA): online methods one task per call, SEARCH every task up
    // to the target (paper §IV-C); again after every replan.
    if (!target_decided()) {
      const auto decide_start = Clock::now();
      Decision decision = allocator->decide(state);
      record.task_planning_time_s += seconds_since(decide_start);
      record.plan_recomputations += decision.plan_recomputations;
      state.replanning = false;
      if (decision.tasks.empty()) {
        record.failure = decision.failure ? decision.failure : RunFailure{Failure::no_plan, ""};
        break;
      }
      decided.insert(decided.end(), decision.tasks.begin(), decision.tasks.end());
      executor->add(decision.tasks);
    }
    // Execute what is ready (MMAS steps with motion).
    bool replanned = false;
    while (!record.failure && !replanned && executor->ready() && !over_time()) {
      const auto step_start = Clock::now();
      Execution e = executor->execute(state);
      record.motion_planning_time_s += seconds_since(step_start) - e.timing_time_s;
      record.timing_time_s += e.timing_time_s;
      record.motion_queries += e.motion_queries;
      record.verification_failures += e.verification_failures;
      switch (e.kind) {
        case Execution::Kind::failed:
          record.failure = std::move(e.failure);
          break;
        case Execution::Kind::replan: {
          // A motion failure of (robot, object) re-enters the allocator (DESIGN §6).
          const Task refused{e.replan.object, e.replan.robot};
          state.failed[refused.robot].insert(refused.object);
          state.replanning = true;
          ++record.replans;
          ++record.replan_causes[e.replan.cause];
          record.replan_log.push_back(std::move(e.replan));
          executor->drop_from(e.task_index);
          decided.resize(static_cast<std::size_t>(e.task_index));
          if (record.replans > options.max_replans) record.failure = RunFailure{Failure::replan_limit, ""};
          replanned = true;
          break;
        }
        case Execution::Kind::executed:
          if (e.duration_s) {
            record.step_durations_s.push_back(*e.duration_s);
            record.step_arms.push_back(std::move(e.arms));
            trapezoid += e.trapezoid_s;
          }
          if (e.motion) record.motions.push_back(std::move(*e.motion));
          // The task's object is out of the clutter (DESIGN §7: its carrying standby).
          for (const Task& task : e.tasks) {
            state.removed.insert(task.object);
            state.last_robot = task.robot;
            ++state.tasks_done;
            state.executed.push_back(task);
            record.sequence.push_back(task);
            if (task.object == clutter.target()) retrieved = true;
          }
          break;
      }
    }
    if (record.failure || replanned) continue;
    if (target_decided() && !executor->ready()) {  // everything decided is executed
      record.success = retrieved;
      if (!retrieved) record.failure = RunFailure{Failure::target_not_retrieved, ""};
      break;
    }
  }
  record.schedule = executor->executed();
  if (record.success && options.motion == MotionMode::planned) {
    double makespan = 0.0;  // the sum of the executed steps' durations (DESIGN §9)
    for (double d : record.step_durations_s) makespan += d;
    record.makespan_s = makespan;
    record.makespan_trapezoid_s = trapezoid;
  }
  record.tamp_time_s = seconds_since(start);
  if (record.success && record.tamp_time_s > options.time_limit_s) {  // retrieved, but too late
    record.success = false;
    record.failure = RunFailure{Failure::time_limit, ""};
  }
  return record;
}

}  // namespace duet
