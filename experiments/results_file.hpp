// Results files (DESIGN §12): a duet.results/1 header line, then one run
// record per line.  This module owns the format: the header as a value, the
// records through run_record_{to,from}_json, reading (resume, merge, the
// summary) and writing (flushed per run, rewritten atomically at the end).
// The Python reader (analysis/duet_analysis/results.py) follows the same
// schema, pinned by the Schema.* tests against analysis/duet_analysis/schema.json.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/instance.hpp"
#include "core/json_io.hpp"
#include "experiments/sweep_plan.hpp"
#include "planners/pipeline/run_record.hpp"

namespace duet {

/// The header of a results file: what the runs were made from.
struct ResultsHeader {
  Scene scene;
  struct Instances {
    std::string file;          // as given on the command line (not compared on resume or merge)
    std::size_t count = 0;
    std::uint64_t digest = 0;  // fnv1a64 of the canonical instances JSON
    GeneratorInfo generator;
  } instances;
  struct Method {
    std::string name, label;
    bool offline = false;
    nlohmann::json parameters = nlohmann::json::object();  // every declared parameter in force
  };
  std::vector<Method> methods;
  std::string motion = "none";  // "none" (task level) or the motion planner's name
  double time_limit_s = 0.0;
  int max_replans = 0;
  nlohmann::json planner;       // with motion: {"name", "parameters"}; null at task level
  std::vector<std::pair<std::string, std::uint64_t>> seeds;  // (instance id, instance seed), file order
  std::uint64_t generator_seed = 0;
  Shard shard;                  // count 1: the whole sweep
  nlohmann::json build;         // duet, commit, compiler, libraries (build_info())
  std::string host, date;       // where and when (not compared)

  /// The methods' names, in the order of the sweep.
  std::vector<std::string> method_names() const;
  /// The instance ids, in file order.
  std::vector<std::string> instance_ids() const;
};

nlohmann::json results_header_to_json(const ResultsHeader& header);
/// InputError at c's pointer for a missing or mistyped field.
ResultsHeader results_header_from_json(const JsonCursor& c);

/// The schema of results files, for other readers (`duet schema`; the Python
/// reader's copy is analysis/duet_analysis/schema.json, pinned by a test):
/// the format, the record keys and when they appear, the header keys, and
/// every name table (failures, replan causes, blockers, motion modes).
nlohmann::json results_schema();

/// What must match between two headers for their runs to belong to one sweep
/// (resume, merge): everything but when, where, how the instances file was
/// spelled (its digest must match) and, with `ignore_shard`, the shard.
nlohmann::json comparable_header(const ResultsHeader& header, bool ignore_shard = false);
/// The first place where two headers differ, as a JSON pointer ("/header/...").
std::string header_difference(const nlohmann::json& a, const nlohmann::json& b);

/// One run of a results file.
struct ResultsLine {
  int line = 0;       // 1-based line number in the file
  std::string text;   // the record as written (kept byte for byte)
  RunRecord record;
};

/// A results file read back.
struct ResultsFile {
  std::string path;
  std::optional<ResultsHeader> header;  // none: killed while writing its header
  std::vector<ResultsLine> runs;
  bool unfinished = false;  // the last line lacks its newline and is no JSON: a kill's leftover, dropped
};

/// Reads and checks a results file: the header, then run records (InputError
/// names the file and "/line/k/..." otherwise).
ResultsFile read_results_file(const std::string& path);

/// Whether a record is an internal error of duet, not the method failing.
bool is_internal_error(const RunRecord& record);

/// Writes a results file as runs finish: the header first, each record
/// flushed at once (a killed sweep loses only the runs in flight), never
/// through a symlink at its name; finish() rewrites it atomically in canonical order.
class ResultsWriter {
 public:
  /// A new file (or an empty one a killed sweep left): InputError if it cannot be written.
  static ResultsWriter create(const std::string& path, const ResultsHeader& header, bool replace_empty);
  /// An existing file to continue: its kept lines are rewritten first (an
  /// unfinished last line is dropped), then new ones are appended.
  static ResultsWriter resume(const std::string& path, const ResultsHeader& header,
                              const std::vector<std::string>& kept_lines);
  ResultsWriter(ResultsWriter&& other) noexcept;
  ResultsWriter& operator=(ResultsWriter&&) = delete;
  ~ResultsWriter();

  void append(const std::string& line);
  /// Closes the file and replaces it atomically by the header and `lines` in order.
  void finish(const std::vector<std::string>& lines);

 private:
  ResultsWriter(std::string path, std::string header_line, std::FILE* file);
  std::string path_, header_line_;
  std::FILE* file_ = nullptr;
};

}  // namespace duet
