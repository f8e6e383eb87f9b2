// duet: the command-line tool (DESIGN §12).
//
// Bad input — a malformed file, an unknown method or scene, a bad flag — gets
// one line on stderr naming the file, the JSON pointer and what is wrong,
// exit status 2, and no output file.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "core/json_io.hpp"
#include "duet_commit.hpp"  // generated at build time: DUET_GIT_COMMIT
#include "core/sampler.hpp"
#include "experiments/merge.hpp"
#include "experiments/reproduce.hpp"
#include "experiments/show.hpp"
#include "experiments/sweep.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/motion/reachability.hpp"

namespace {

constexpr int kBadInput = 2;

int fail(const std::string& line) {
  std::fprintf(stderr, "duet: error: %s\n", line.c_str());
  return kBadInput;
}

std::uint64_t parse_seed(const std::string& text) {
  const bool digits = !text.empty() && text.size() <= 20 && text.find_first_not_of("0123456789") == std::string::npos;
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE)
    throw duet::InputError("--seed", "", "expected an integer from 0 to 18446744073709551615, found \"" + text + "\"");
  return v;
}

// A finite positive number of seconds.  (CLI11's PositiveNumber lets "nan"
// through, which the results header stores as null: never resumable.)
double parse_time_limit(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = text.empty() ? 0.0 : std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v) || !(v > 0.0))
    throw duet::InputError("--time-limit", "", "expected a finite positive number of seconds, found \"" + text + "\"");
  return v;
}

std::string default_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace duet;
  CLI::App app{"Duet: two-arm object retrieval in clutter (Ahn, Kim, Nam, ICRA 2022), reproducibly"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(DUET_VERSION) + " (" + DUET_GIT_COMMIT + ")");

  // generate
  std::string scene_name = "paper", out;
  int objects = 0, count = 0;
  std::string seed_text;
  auto* generate = app.add_subcommand("generate", "draw a seeded instance set");
  generate->add_option("--scene", scene_name, "scene preset or JSON file")->capture_default_str();
  generate->add_option("--objects", objects, "objects per instance (N)")->required()->check(CLI::Range(2, kMaxObjects));
  generate->add_option("--count", count, "number of instances")->required()->check(CLI::Range(1, 1000000));
  generate->add_option("--seed", seed_text, "seed of the set (0 to 2^64-1)")->required();
  generate->add_option("--out", out, "instances file to write")->required();

  // run
  SweepOptions sweep;
  std::string methods = "search,greedy,distance,random";
  sweep.motion = "rrtconnect";
  auto* run = app.add_subcommand("run", "run methods on an instance set into a results file");
  run->add_option("--instances", sweep.instances_path, "instances file")->required();
  run->add_option("--methods", methods, "comma-separated methods (" + allocator_names() + ")")->capture_default_str();
  run->add_option("--motion", sweep.motion, "rrtconnect (default) or none (task level)")
      ->check(CLI::IsMember({"rrtconnect", "none"}))->capture_default_str();
  run->add_option("--workers", sweep.workers, "parallel runs")->check(CLI::Range(1, 256))->capture_default_str();
  run->add_flag("--resume", sweep.resume, "continue an interrupted results file");
  std::string time_limit_text = default_text(sweep.run.time_limit_s);
  run->add_option("--time-limit", time_limit_text, "seconds per run (finite, positive)")->capture_default_str();
  run->add_option("--max-replans", sweep.run.max_replans, "replans before a run fails")->check(CLI::Range(0, 100000))->capture_default_str();
  bool no_progress = false;
  run->add_flag("--no-progress", no_progress, "no progress display");
  run->add_option("--trajectories", sweep.trajectories, "folder for one trajectory file per run");
  run->add_option("--out", sweep.out, "results file (JSONL)")->required();
  std::string shard_text;
  auto* shard_option = run->add_option("--shard", shard_text, "run only slice i of n (0 <= i < n; join the files with duet merge)");

  // merge
  std::vector<std::string> merge_inputs;
  std::string merge_out;
  auto* merge = app.add_subcommand("merge", "join the results files of a sharded sweep into one");
  merge->add_option("files", merge_inputs, "results files of the shards (duet run --shard i/n)")->required();
  merge->add_option("--out", merge_out, "results file to write")->required();

  // show
  ShowOptions show;
  auto* show_cmd = app.add_subcommand("show", "draw an instance, its T-graphs, plans and an allocation as SVG");
  show_cmd->add_option("--instances", show.instances_path, "instances file")->required();
  show_cmd->add_option("--instance", show.instance, "instance id or index (default: the first)");
  show_cmd->add_option("--method", show.method, "method whose allocation is drawn")->capture_default_str();
  show_cmd->add_option("--out", show.out, "SVG file to write")->required();

  // calibrate
  std::string calibrate_scene_name = "paper", calibrate_out;
  double calibrate_spacing = 0.05;
  auto* calibrate = app.add_subcommand("calibrate", "compute a scene's standby configurations and reach grid (IK)");
  calibrate->add_option("--scene", calibrate_scene_name, "scene preset or JSON file")->capture_default_str();
  calibrate->add_option("--spacing", calibrate_spacing, "reach grid spacing (m)")->check(CLI::Range(0.01, 0.5))->capture_default_str();
  calibrate->add_option("--out", calibrate_out, "scene JSON file to write")->required();

  // reproduce
  ReproduceOptions reproduce;
  reproduce.motion = "rrtconnect";
  auto* repro = app.add_subcommand("reproduce", "the paper protocol end to end (DESIGN §10)");
  repro->add_option("--out", reproduce.out, "output folder")->capture_default_str();
  repro->add_option("--workers", reproduce.workers, "parallel runs")->check(CLI::Range(1, 256))->capture_default_str();
  repro->add_option("--motion", reproduce.motion, "rrtconnect (default) or none (task level)")
      ->check(CLI::IsMember({"rrtconnect", "none"}))->capture_default_str();

  // Name an unknown command plainly (CLI11 would only say one is required).
  const std::string first = argc > 1 ? argv[1] : "";
  if (!first.empty() && first[0] != '-' && first != "generate" && first != "run" && first != "show" &&
      first != "reproduce" && first != "calibrate" && first != "merge")
    return fail(std::string("unknown command \"") + argv[1] +
                "\" (known: generate, run, merge, show, reproduce, calibrate)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    if (what.find('\n') != std::string::npos) what = what.substr(0, what.find('\n'));
    return fail(what + " (see duet --help)");
  }

  try {
    if (generate->parsed()) {
      const std::uint64_t seed = parse_seed(seed_text);
      const Scene scene = load_scene(scene_name);
      check_standby_clear(scene, scene_name);
      const InstanceSet set = generate_instances(scene, objects, count, seed);
      write_file_atomic(out, dump_pretty(instances_to_json(set)));
      std::fprintf(stderr, "duet: wrote %d instances of %d objects to %s\n", count, objects, out.c_str());
    } else if (run->parsed()) {
      sweep.methods = parse_methods(methods);
      sweep.progress = !no_progress;
      sweep.run.time_limit_s = parse_time_limit(time_limit_text);
      // Given means checked: --shard "" is an error, not "no shard".
      if (shard_option->count() > 0) parse_shard(shard_text, sweep.shard_index, sweep.shard_count);
      const SweepSummary s = run_sweep(sweep);
      std::fprintf(stderr, "duet: %d runs in %s (%d resumed, %d run now, %d unsuccessful) in %.2f s\n", s.total,
                   sweep.out.c_str(), s.resumed, s.ran, s.failures, s.wall_s);
      if (s.errors > 0) return 1;
    } else if (merge->parsed()) {
      const MergeSummary s = merge_results(merge_inputs, merge_out);
      std::fprintf(stderr, "duet: merged %d files into %s: %d runs, %d unsuccessful\n", s.files, merge_out.c_str(),
                   s.runs, s.failures);
    } else if (show_cmd->parsed()) {
      if (!find_allocator(show.method))
        throw InputError("--method", "", "unknown method \"" + show.method + "\" (known: " + allocator_names() + ")");
      write_show_svg(show);
      std::fprintf(stderr, "duet: wrote %s\n", show.out.c_str());
    } else if (calibrate->parsed()) {
      const Scene scene = calibrate_scene(load_scene(calibrate_scene_name), calibrate_spacing);
      write_file_atomic(calibrate_out, dump_pretty(scene_to_json(scene)));
      std::fprintf(stderr, "duet: wrote the calibrated scene to %s\n", calibrate_out.c_str());
    } else if (repro->parsed()) {
      return run_reproduce(reproduce);
    }
  } catch (const InputError& e) {
    return fail(e.what());
  } catch (const SamplingError& e) {
    return fail(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "duet: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
