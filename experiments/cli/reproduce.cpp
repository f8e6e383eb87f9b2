// duet reproduce: the paper protocol end to end (DESIGN §10).
#include <memory>

#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/reproduce.hpp"

namespace duet {

CommandAction declare_reproduce(CLI::App& c) {
  auto o = std::make_shared<ReproduceOptions>();
  c.add_option("--out", o->out, "output folder")->capture_default_str();
  c.add_option("--workers", o->workers, "parallel runs")->check(CLI::Range(1, 256))->capture_default_str();
  c.add_option("--count", o->count, "instances per N (the first 30 are the paper-sized set)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c.add_option("--scene", o->scene, "scene preset or JSON file (paper-v1: the first reproduction's)")->capture_default_str();
  c.add_option("--motion", o->motion, "rrtconnect (default) or none (task level)")
      ->check(CLI::IsMember({"rrtconnect", "none"}))
      ->capture_default_str();
  return [o] {
    check_output("--out", o->out, OutputKind::folder, {o->scene});
    return run_reproduce(*o);
  };
}

}  // namespace duet
