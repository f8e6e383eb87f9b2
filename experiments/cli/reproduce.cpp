// duet reproduce: the paper protocol end to end (DESIGN §10).
#include <memory>

#include "experiments/cli/command.hpp"
#include "experiments/reproduce.hpp"

namespace duet {

CommandAction declare_reproduce(CLI::App& c) {
  auto o = std::make_shared<ReproduceOptions>();
  c.add_option("--out", o->out, "output folder")->capture_default_str();
  c.add_option("--workers", o->workers, "parallel runs")->check(CLI::Range(1, 256))->capture_default_str();
  c.add_option("--motion", o->motion, "rrtconnect (default) or none (task level)")
      ->check(CLI::IsMember({"rrtconnect", "none"}))
      ->capture_default_str();
  return [o] { return run_reproduce(*o); };
}

}  // namespace duet
