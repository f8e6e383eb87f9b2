// duet report: analysis/report.py on results files (tables, paired
// statistics, the claim check, figures), from any folder: the installed copy
// beside the binary, else the source tree it was built from.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/json_io.hpp"
#include "experiments/analysis_call.hpp"
#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"

namespace duet {

CommandAction declare_report(CLI::App& c) {
  struct Options {
    std::vector<std::string> results;
    std::string out, reference;
  };
  auto o = std::make_shared<Options>();
  c.add_option("results", o->results, "results files (duet run, duet merge), any N")->required();
  c.add_option("--out", o->out, "output folder (created if needed)")->required();
  c.add_option("--reference", o->reference, "the method compared with all others (default search)");
  return [o] {
    check_output("--out", o->out, OutputKind::folder, o->results);
    for (const std::string& f : o->results) {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(f, ec)) throw InputError(f, "", "is not a results file that can be read");
    }
    std::vector<std::string> args{"--out", o->out};
    if (!o->reference.empty()) args.insert(args.end(), {"--reference", o->reference});
    args.insert(args.end(), o->results.begin(), o->results.end());
    // The command line is not printed first: a bad-input error of the analysis stays one line.
    const std::string how = run_analysis("report.py", args, "duet report", false);
    if (how.empty()) {
      std::fprintf(stderr, "duet report: wrote %s (%s)\n", o->out.c_str(), analysis_script("report.py").c_str());
      return 0;
    }
    if (how == "exited with status 2") return 2;  // bad input: the analysis said where, on one line
    std::fprintf(stderr, "duet report: the analysis %s\n", how.c_str());
    return 1;
  };
}

}  // namespace duet
