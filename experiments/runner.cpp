#include "experiments/runner.hpp"

#include <atomic>
#include <mutex>
#include <thread>

#include "core/json_io.hpp"
#include "experiments/trajectory.hpp"

namespace duet {

void run_jobs(const Scene& scene, const std::vector<RunJob>& jobs, const RunnerOptions& options,
              const std::vector<RunObserver*>& observers) {
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  RunOptions run = options.run;
  run.keep_motions = !options.trajectories.empty();
  auto worker = [&] {
    for (std::size_t j = next++; j < jobs.size(); j = next++) {
      const RunJob& job = jobs[j];
      const Instance& inst = *job.instance;
      RunRecord record;
      try {
        record = run_pipeline(scene, inst, job.method, run);
        if (run.keep_motions)
          write_file_atomic(options.trajectories + "/" + inst.id + "__" + job.method + ".json",
                            trajectory_to_json(record, scene, inst).dump() + "\n");
      } catch (const std::exception& e) {
        record = RunRecord{};
        record.instance = inst.id;
        record.objects = inst.object_count();
        record.method = job.method;
        record.failure = RunFailure{Failure::internal_error, std::string(": ") + e.what()};
      }
      FinishedRun done{job, run_record_to_json(record).dump(), record.success,
                       record.failure.kind == Failure::internal_error, failure_text(record.failure)};
      std::lock_guard<std::mutex> lock(mutex);
      for (RunObserver* o : observers) o->finished(done);
    }
  };
  const int threads = std::min<int>(options.workers, std::max<int>(1, static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

}  // namespace duet
