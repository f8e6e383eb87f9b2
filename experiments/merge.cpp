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

}  // namespace

MergeSummary merge_results(const std::vector<std::string>& inputs, const std::string& out) {
  if (inputs.empty()) throw InputError("duet merge", "", "needs at least one results file");
  std::error_code ec;
  if (std::filesystem::exists(out, ec)) throw InputError(out, "", "already exists; remove it or choose another --out");
  std::vector<ResultsFile> parts;
  for (const std::string& path : inputs) parts.push_back(read_part(path));

  // One sweep: the same header but for host, date, file spelling and shard.
  const ResultsFile& first = parts.front();
  const nlohmann::json reference = comparable_header(*first.header, true);
  for (const ResultsFile& p : parts) {
    const nlohmann::json mine = comparable_header(*p.header, true);
    if (mine != reference)
      throw InputError(p.path, header_difference(reference, mine),
                       "differs from " + first.path + ": not a shard of the same sweep");
  }

  // Shards: one file per index of one count.
  const int count = first.header->shard.count;
  std::map<int, const ResultsFile*> by_index;
  for (const ResultsFile& p : parts) {
    const Shard& shard = p.header->shard;
    if (shard.count != count)
      throw InputError(p.path, "/header/shard", "is of " + std::to_string(shard.count) + " shards, " + first.path +
                                                    " of " + std::to_string(count));
    if (by_index.count(shard.index))
      throw InputError(p.path, "/header/shard/index",
                       "shard " + std::to_string(shard.index) + " is also " + by_index[shard.index]->path);
    by_index[shard.index] = &p;
  }
  for (int i = 0; i < count; ++i)
    if (!by_index.count(i))
      throw InputError(first.path, "/header/shard/count",
                       "is " + std::to_string(count) + " but shard " + std::to_string(i) + "/" + std::to_string(count) +
                           " is not among the " + std::to_string(parts.size()) + " files given");

  // The sweep's runs in canonical order: instances as in the header's seeds, methods as given.
  const ResultsFile& zero = *by_index.at(0);
  const SweepPlan plan{zero.header->instance_ids(), zero.header->method_names(), Shard{0, count}};
  std::map<RunKey, std::size_t> index_of;
  for (std::size_t g = 0; g < plan.size(); ++g)
    if (!index_of.emplace(plan.key(g), g).second)
      throw InputError(zero.path, "/header", "names run " + plan.key(g).first + " / " + plan.key(g).second + " twice");

  std::vector<std::string> runs(plan.size()), where(plan.size());
  MergeSummary summary;
  for (const ResultsFile& p : parts)
    for (const ResultsLine& run : p.runs) {
      const RunKey key{run.record.instance, run.record.method};
      const std::string at = "/line/" + std::to_string(run.line);
      const auto it = index_of.find(key);
      if (it == index_of.end())
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " is not in the sweep's header");
      if (plan.shard_of(it->second) != p.header->shard.index)
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " belongs to shard " +
                                         std::to_string(plan.shard_of(it->second)));
      if (!runs[it->second].empty())
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " is also in " + where[it->second]);
      if (is_internal_error(run.record))
        throw InputError(p.path, at + "/failure", "is an internal error of duet: rerun that shard with --resume first");
      runs[it->second] = run.text;
      where[it->second] = p.path;
      if (!run.record.success) ++summary.failures;
    }
  for (std::size_t g = 0; g < runs.size(); ++g)
    if (runs[g].empty()) {
      const ResultsFile& p = *by_index.at(plan.shard_of(g));
      throw InputError(p.path, "", "misses run " + plan.key(g).first + " / " + plan.key(g).second +
                                       ": finish that shard with --resume first");
    }

  ResultsHeader merged = *zero.header;
  merged.shard = Shard{};
  std::string text = nlohmann::json{{"format", kResultsFormat}, {"header", results_header_to_json(merged)}}.dump() + "\n";
  for (const std::string& line : runs) text += line + "\n";
  write_file_atomic(out, text);
  summary.files = static_cast<int>(parts.size());
  summary.runs = static_cast<int>(runs.size());
  return summary;
}

}  // namespace duet
