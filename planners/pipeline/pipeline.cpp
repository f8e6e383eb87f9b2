#include "planners/pipeline/pipeline.hpp"

#include <chrono>
#include <stdexcept>

#include "core/random.hpp"
#include "core/tgraph.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/pipeline/motion_run.hpp"

namespace duet {

std::uint64_t run_seed(const Instance& instance, const std::string& method) {
  return derive_seed(instance.seed, hash_name(method));
}

const AllocatorInfo& allocator_or_throw(const std::string& method) {
  const AllocatorInfo* info = find_allocator(method);
  if (!info) throw std::invalid_argument("unknown method \"" + method + "\" (known: " + allocator_names() + ")");
  return *info;
}

RunRecord empty_record(const Instance& instance, const std::string& method) {
  RunRecord record;
  record.instance = instance.id;
  record.objects = instance.object_count();
  record.method = method;
  return record;
}

std::vector<Task> next_tasks(Allocator& allocator, AllocationState& state, RunRecord& record) {
  Decision decision = allocator.decide(state);
  record.plan_recomputations += decision.plan_recomputations;
  state.replanning = false;
  if (decision.tasks.empty()) record.failure = decision.failure.empty() ? "no plan" : decision.failure;
  return std::move(decision.tasks);
}

void finish_record(RunRecord& record, double tamp_time_s, double time_limit_s) {
  record.tamp_time_s = tamp_time_s;
  if (record.success && tamp_time_s > time_limit_s) {  // retrieved, but too late
    record.success = false;
    record.failure = "time limit";
  }
}

RunRecord run_pipeline(const Scene& scene, const Instance& instance, const std::string& method,
                       const RunOptions& options) {
  if (options.motion) return run_with_motion(scene, instance, method, options);
  const AllocatorInfo& info = allocator_or_throw(method);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  RunRecord record = empty_record(instance, method);
  const Clutter clutter(instance, scene);
  const std::unique_ptr<Allocator> allocator = info.create(run_seed(instance, method), allocator_parameters(info));
  AllocationState state;
  state.clutter = &clutter;
  state.failed.assign(static_cast<std::size_t>(scene.robot_count()), ObjectSet{});
  int attempts = 0;

  while (record.failure.empty() && !record.success) {
    if (elapsed() > options.time_limit_s) {
      record.failure = "time limit";
      break;
    }
    const std::vector<Task> tasks = next_tasks(*allocator, state, record);
    if (tasks.empty()) break;
    if (elapsed() > options.time_limit_s) {
      record.failure = "time limit";
      break;
    }
    for (const Task& task : tasks) {
      // An allocator may only choose what its robot can access (DESIGN §5).
      if (!clutter.can_access(task.robot, task.object, state.removed, state.failed_of(task.robot)))
        throw std::logic_error(method + " chose an inaccessible task");
      if (options.feasible && !options.feasible(task, attempts++)) {
        state.failed[static_cast<std::size_t>(task.robot - 1)].insert(task.object);
        ++record.replans;
        state.replanning = true;
        if (record.replans > options.max_replans) record.failure = "replan limit";
        break;
      }
      state.removed.insert(task.object);
      state.last_robot = task.robot;
      ++state.tasks_done;
      record.sequence.push_back(task);
      if (task.object == clutter.target()) {
        record.success = true;
        break;
      }
    }
  }
  record.schedule = sequence_actions(record.sequence);
  finish_record(record, elapsed(), options.time_limit_s);
  return record;
}

}  // namespace duet
