// duet: the command-line tool (DESIGN §12).  The subcommands live in
// experiments/cli/, one file each.
//
// Bad input — a malformed file, an unknown method or scene, a bad flag — gets
// one line on stderr naming the file, the JSON pointer and what is wrong,
// exit status 2, and no output file.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

#include "core/json_io.hpp"
#include "core/sampler.hpp"
#include "duet_commit.hpp"  // generated at build time: DUET_GIT_COMMIT
#include "experiments/cli/command.hpp"

namespace {

constexpr int kBadInput = 2;

int fail(const std::string& line) {
  std::fprintf(stderr, "duet: error: %s\n", line.c_str());
  return kBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace duet;
  CLI::App app{"Duet: two-arm object retrieval in clutter (Ahn, Kim, Nam, ICRA 2022), reproducibly"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(DUET_VERSION) + " (" + DUET_GIT_COMMIT + ")");
  std::vector<std::pair<CLI::App*, CommandAction>> declared;
  std::string names;
  for (const Command& command : commands()) {
    CLI::App* sub = app.add_subcommand(command.name, command.help);
    declared.emplace_back(sub, command.declare(*sub));
    names += (names.empty() ? "" : ", ") + std::string(command.name);
  }

  // Name an unknown command plainly (CLI11 would only say one is required).
  const std::string first = argc > 1 ? argv[1] : "";
  bool known = first.empty() || first[0] == '-';
  for (const Command& command : commands()) known = known || first == command.name;
  if (!known) return fail("unknown command \"" + first + "\" (known: " + names + ")");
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
    for (const auto& [sub, action] : declared)
      if (sub->parsed()) return action();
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
