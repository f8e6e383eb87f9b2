// duet merge: the shards of one sweep joined into the single-process file;
// with --check, where every shard stands, writing nothing.
#include <cstdio>
#include <memory>
#include <string>

#include "core/json_io.hpp"
#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/merge.hpp"

namespace duet {
namespace {

// One line per shard, then the verdict; 0 when merge would succeed, 1 otherwise.
int report_shards(const std::vector<std::string>& inputs) {
  std::vector<std::string> unstarted;
  const std::vector<ShardState> states = check_shards(inputs, &unstarted);
  for (const std::string& path : unstarted)
    std::printf("%s: no header yet: unfinished (its shard has not started writing; run it again with --resume)\n", path.c_str());
  if (states.empty()) {
    std::printf("incomplete: no shard has started\n");
    return 1;
  }
  std::string incomplete;
  for (const ShardState& s : states) {
    const std::string name = "shard " + std::to_string(s.index) + "/" + std::to_string(states.size());
    if (s.path.empty()) {
      std::printf("%s: missing (no file given)\n", name.c_str());
    } else {
      std::string what = std::to_string(s.done) + " of " + std::to_string(s.expected) + " runs";
      if (s.internal_errors) what += ", " + std::to_string(s.internal_errors) + " internal errors to rerun";
      if (s.unfinished) what += ", the last line cut off";
      std::printf("%s: %s: %s: %s\n", name.c_str(), s.path.c_str(), what.c_str(),
                  s.complete() ? "complete" : "unfinished (run it again with --resume)");
    }
    if (!s.complete()) incomplete += (incomplete.empty() ? "" : ", ") + std::to_string(s.index);
  }
  if (incomplete.empty() && unstarted.empty()) {
    std::printf("all %zu shards complete: duet merge can join them\n", states.size());
    return 0;
  }
  if (incomplete.empty()) {
    std::printf("incomplete: %zu file%s with no header yet\n", unstarted.size(), unstarted.size() == 1 ? "" : "s");
    return 1;
  }
  std::printf("incomplete: shard%s %s of %zu\n", incomplete.find(',') == std::string::npos ? "" : "s",
              incomplete.c_str(), states.size());
  return 1;
}

}  // namespace

CommandAction declare_merge(CLI::App& c) {
  struct Options {
    std::vector<std::string> inputs;
    std::string out;
    bool check = false;
  };
  auto o = std::make_shared<Options>();
  c.add_option("files", o->inputs, "results files of the shards (duet run --shard i/n)")->required();
  c.add_option("--out", o->out, "results file to write");
  c.add_flag("--check", o->check,
             "write nothing: say which shards are missing or unfinished (exit 0: all complete, 1: not yet)");
  return [o] {
    if (o->check) {
      if (!o->out.empty()) throw InputError("--out", "", "is not used with --check, which writes nothing");
      return report_shards(o->inputs);
    }
    if (o->out.empty()) throw InputError("--out", "", "is required (or --check)");
    check_output("--out", o->out, OutputKind::results, o->inputs);
    const MergeSummary s = merge_results(o->inputs, o->out);
    std::fprintf(stderr, "duet: merged %d files into %s: %d runs, %d unsuccessful\n", s.files, o->out.c_str(), s.runs,
                 s.failures);
    return 0;
  };
}

}  // namespace duet
