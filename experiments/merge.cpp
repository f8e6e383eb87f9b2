#include "experiments/merge.hpp"

#include <filesystem>
#include <map>

#include "core/json_io.hpp"
#include "experiments/results_file.hpp"
#include "experiments/sweep_plan.hpp"

namespace duet {
namespace {

ResultsFile read_part(const std::string& path) {
  ResultsFile file = read_results_file(path);
  if (file.unfinished || !file.header)
    throw InputError(path, "/line/" + std::to_string(!file.header ? 1 : file.runs.empty() ? 2 : file.runs.back().line + 1),
                     "ends in an unfinished record: finish that sweep with --resume first");
  return file;
}

// The files of one sweep, validated: the same header but for host, date,
// file spelling and shard; one file per shard index of one count; every run
// in the header's sweep and in its own shard, once.
struct ShardSet {
  std::vector<ResultsFile> parts;
  std::map<int, const ResultsFile*> by_index;
  int count = 1;
  SweepPlan plan;
  std::vector<std::string> runs, where;  // by canonical index: the record's line, its file
};

// `unstarted` (check mode): where to list files that hold no header yet
// (empty, or cut off in their first line), instead of refusing them.
ShardSet read_shards(const std::vector<std::string>& inputs, bool finished, std::vector<std::string>* unstarted = nullptr) {
  if (inputs.empty()) throw InputError("duet merge", "", "needs at least one results file");
  ShardSet set;
  for (const std::string& path : inputs) {
    std::error_code ec;
    if (unstarted && std::filesystem::is_regular_file(path, ec) && std::filesystem::file_size(path, ec) == 0) {
      unstarted->push_back(path);
      continue;
    }
    ResultsFile file = finished ? read_part(path) : read_results_file(path);
    if (!file.header) {
      if (unstarted) {
        unstarted->push_back(path);
        continue;
      }
      throw InputError(path, "/line/1", "has no header yet: its shard has not started writing");
    }
    set.parts.push_back(std::move(file));
  }
  if (set.parts.empty()) return set;  // check mode, nothing started
  const ResultsFile& first = set.parts.front();
  const nlohmann::json reference = comparable_header(*first.header, true);
  for (const ResultsFile& p : set.parts) {
    const nlohmann::json mine = comparable_header(*p.header, true);
    if (mine != reference)
      throw InputError(p.path, header_difference(reference, mine),
                       "differs from " + first.path + ": not a shard of the same sweep");
  }
  set.count = first.header->shard.count;
  for (const ResultsFile& p : set.parts) {
    const Shard& shard = p.header->shard;
    if (shard.count != set.count)
      throw InputError(p.path, "/header/shard", "is of " + std::to_string(shard.count) + " shards, " + first.path +
                                                    " of " + std::to_string(set.count));
    if (set.by_index.count(shard.index))
      throw InputError(p.path, "/header/shard/index",
                       "shard " + std::to_string(shard.index) + " is also " + set.by_index[shard.index]->path);
    set.by_index[shard.index] = &p;
  }
  // The sweep's runs in canonical order: instances as in the header's seeds, methods as given.
  set.plan = SweepPlan{first.header->instance_ids(), first.header->method_names(), Shard{0, set.count}};
  std::map<RunKey, std::size_t> index_of;
  for (std::size_t g = 0; g < set.plan.size(); ++g)
    if (!index_of.emplace(set.plan.key(g), g).second)
      throw InputError(first.path, "/header",
                       "names run " + set.plan.key(g).first + " / " + set.plan.key(g).second + " twice");
  set.runs.assign(set.plan.size(), {});
  set.where.assign(set.plan.size(), {});
  for (const ResultsFile& p : set.parts)
    for (const ResultsLine& run : p.runs) {
      const RunKey key{run.record.instance, run.record.method};
      const std::string at = "/line/" + std::to_string(run.line);
      const auto it = index_of.find(key);
      if (it == index_of.end())
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " is not in the sweep's header");
      if (set.plan.shard_of(it->second) != p.header->shard.index)
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " belongs to shard " +
                                         std::to_string(set.plan.shard_of(it->second)));
      if (!set.runs[it->second].empty())
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " is also in " + set.where[it->second]);
      set.runs[it->second] = run.text;
      set.where[it->second] = p.path;
    }
  return set;
}

}  // namespace

std::vector<ShardState> check_shards(const std::vector<std::string>& inputs, std::vector<std::string>* unstarted) {
  const ShardSet set = read_shards(inputs, false, unstarted);
  std::vector<ShardState> states(static_cast<std::size_t>(set.count));
  for (int i = 0; i < set.count; ++i) states[static_cast<std::size_t>(i)].index = i;
  for (std::size_t g = 0; g < set.plan.size(); ++g) ++states[static_cast<std::size_t>(set.plan.shard_of(g))].expected;
  for (const auto& [index, file] : set.by_index) {
    ShardState& s = states[static_cast<std::size_t>(index)];
    s.path = file->path;
    s.unfinished = file->unfinished;
    for (const ResultsLine& run : file->runs) {
      ++s.done;
      s.internal_errors += is_internal_error(run.record);
    }
  }
  return states;
}

MergeSummary merge_results(const std::vector<std::string>& inputs, const std::string& out) {
  std::error_code ec;
  if (std::filesystem::exists(out, ec)) throw InputError(out, "", "already exists; remove it or choose another --out");
  const ShardSet set = read_shards(inputs, true);
  const ResultsFile& first = set.parts.front();
  for (int i = 0; i < set.count; ++i)
    if (!set.by_index.count(i))
      throw InputError(first.path, "/header/shard/count",
                       "is " + std::to_string(set.count) + " but shard " + std::to_string(i) + "/" +
                           std::to_string(set.count) + " is not among the " + std::to_string(set.parts.size()) +
                           " files given");
  MergeSummary summary;
  for (const ResultsFile& p : set.parts)
    for (const ResultsLine& run : p.runs) {
      if (is_internal_error(run.record))
        throw InputError(p.path, "/line/" + std::to_string(run.line) + "/failure",
                         "is an internal error of duet: rerun that shard with --resume first");
      if (!run.record.success) ++summary.failures;
    }
  for (std::size_t g = 0; g < set.runs.size(); ++g)
    if (set.runs[g].empty()) {
      const ResultsFile& p = *set.by_index.at(set.plan.shard_of(g));
      throw InputError(p.path, "", "misses run " + set.plan.key(g).first + " / " + set.plan.key(g).second +
                                       ": finish that shard with --resume first");
    }
  const ResultsFile& zero = *set.by_index.at(0);
  ResultsHeader merged = *zero.header;
  merged.shard = Shard{};
  std::string text = nlohmann::json{{"format", kResultsFormat}, {"header", results_header_to_json(merged)}}.dump() + "\n";
  for (const std::string& line : set.runs) text += line + "\n";
  write_file_atomic(out, text);
  summary.files = static_cast<int>(set.parts.size());
  summary.runs = static_cast<int>(set.runs.size());
  return summary;
}

}  // namespace duet
