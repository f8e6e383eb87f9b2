// duet merge: the shards of one sweep joined into the single-process file.
#include <cstdio>
#include <memory>

#include "experiments/cli/command.hpp"
#include "experiments/merge.hpp"

namespace duet {

CommandAction declare_merge(CLI::App& c) {
  struct Options {
    std::vector<std::string> inputs;
    std::string out;
  };
  auto o = std::make_shared<Options>();
  c.add_option("files", o->inputs, "results files of the shards (duet run --shard i/n)")->required();
  c.add_option("--out", o->out, "results file to write")->required();
  return [o] {
    const MergeSummary s = merge_results(o->inputs, o->out);
    std::fprintf(stderr, "duet: merged %d files into %s: %d runs, %d unsuccessful\n", s.files, o->out.c_str(), s.runs,
                 s.failures);
    return 0;
  };
}

}  // namespace duet
