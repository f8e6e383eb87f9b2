// The subcommands of the duet tool (DESIGN §12), one file each in this
// folder: each declares its options on a CLI11 subcommand and returns what runs
// once they are parsed.  A new subcommand is one new file plus one line in
// commands.cpp.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace duet {

/// What runs once the command line is parsed: the exit status; InputError for bad input.
using CommandAction = std::function<int()>;

struct Command {
  const char* name;
  const char* help;
  /// Declares the options on the subcommand; the action reads what they parsed.
  CommandAction (*declare)(CLI::App& subcommand);
};

/// Every subcommand, in the order of `duet --help`.
const std::vector<Command>& commands();

// One per file.
CommandAction declare_generate(CLI::App& c);
CommandAction declare_run(CLI::App& c);
CommandAction declare_merge(CLI::App& c);
CommandAction declare_show(CLI::App& c);
CommandAction declare_view(CLI::App& c);
CommandAction declare_calibrate(CLI::App& c);
CommandAction declare_agreement(CLI::App& c);
CommandAction declare_report(CLI::App& c);
CommandAction declare_reproduce(CLI::App& c);
CommandAction declare_study(CLI::App& c);
CommandAction declare_durations(CLI::App& c);
CommandAction declare_schema(CLI::App& c);
CommandAction declare_params(CLI::App& c);

// Shared flag parsers: InputError naming the flag.
/// An integer from 0 to 2^64 - 1.
std::uint64_t parse_seed(const std::string& text);
/// A finite positive number of seconds.  (CLI11's PositiveNumber lets "nan"
/// through, which the results header stores as null: never resumable.)
double parse_time_limit(const std::string& text);
/// A number as the help text shows a default.
std::string default_text(double v);

}  // namespace duet
