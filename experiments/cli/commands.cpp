#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/json_io.hpp"
#include "experiments/cli/command.hpp"

namespace duet {

const std::vector<Command>& commands() {
  static const std::vector<Command> all{
      {"generate", "draw a seeded instance set", declare_generate},
      {"run", "run methods on an instance set into a results file", declare_run},
      {"merge", "join the results files of a sharded sweep into one", declare_merge},
      {"show", "draw an instance, its T-graphs, plans and an allocation as SVG", declare_show},
      {"view", "one run as a self-contained 3-D page with a timeline (HTML, works offline)", declare_view},
      {"report", "tables, paired statistics, the claim check and figures of results files (analysis/report.py)", declare_report},
      {"reproduce", "the paper protocol end to end (DESIGN §10)", declare_reproduce},
      {"study", "a regime study: scene keys x N x methods, then the regime report (DESIGN §14)", declare_study},
      {"durations", "fit or check MAKESPAN's duration model on timed runs", declare_durations},
      {"calibrate", "compute a scene's standby configurations and reach grid (IK)", declare_calibrate},
      {"agreement", "the ORP-motion agreement: T-graph-accessible picks that have a collision-free grasp", declare_agreement},
      {"params", "list the declared parameters of every method and motion planner (for run --param)", declare_params},
      {"schema", "print the results files' schema (record keys, name tables) as JSON", declare_schema},
  };
  return all;
}

std::uint64_t parse_seed(const std::string& text) {
  const bool digits = !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE)
    throw InputError("--seed", "", "expected an integer from 0 to 18446744073709551615, found \"" + text + "\"");
  return v;
}

double parse_time_limit(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v) || !(v > 0.0))
    throw InputError("--time-limit", "", "expected a finite positive number of seconds, found \"" + text + "\"");
  return v;
}

std::string default_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace duet
