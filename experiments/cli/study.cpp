// duet study: a regime study over scene keys (experiments/study.hpp).
#include <memory>

#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/study.hpp"

namespace duet {

CommandAction declare_study(CLI::App& c) {
  struct Options {
    StudyOptions study;
    std::string shard;
    bool no_progress = false;
    CLI::Option* shard_option = nullptr;
  };
  auto o = std::make_shared<Options>();
  c.add_option("--plan", o->study.plan, "study plan (duet.study-plan/1; docs/formats.md)")->required();
  c.add_option("--out", o->study.out, "study folder")->required();
  c.add_option("--workers", o->study.workers, "parallel runs")->check(CLI::Range(1, 256))->capture_default_str();
  c.add_flag("--resume", o->study.resume, "continue an interrupted study (and merge finished shards)");
  o->shard_option = c.add_option("--shard", o->shard, "run only slice i of n of every cell (0 <= i < n)");
  c.add_flag("--no-progress", o->no_progress, "no progress display");
  return [o] {
    check_output("--out", o->study.out, OutputKind::folder, {o->study.plan});
    if (o->shard_option->count() > 0) o->study.shard = parse_shard(o->shard);
    o->study.progress = !o->no_progress;
    return run_study(o->study);
  };
}

}  // namespace duet
