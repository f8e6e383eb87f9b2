// duet schema: the results files' schema as JSON on stdout, for readers in
// other languages (the Python analysis keeps a copy, pinned by a test).
#include <cstdio>

#include "core/json_io.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/results_file.hpp"

namespace duet {

CommandAction declare_schema(CLI::App&) {
  return [] {
    std::printf("%s", dump_pretty(results_schema()).c_str());
    return 0;
  };
}

}  // namespace duet
