#include "experiments/merge.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <map>

#include "core/json_io.hpp"
#include "experiments/sweep.hpp"

namespace duet {
namespace {

using nlohmann::json;
using RunKey = std::pair<std::string, std::string>;  // (instance id, method)

struct Part {
  std::string path;
  json header;
  int shard_index = 0, shard_count = 1;
  std::vector<ResultsFile::Run> runs;
};

Part read_part(const std::string& path) {
  ResultsFile file = read_results_file(path);
  if (file.unfinished)
    throw InputError(path, "/line/" + std::to_string(file.header.is_null() ? 1 : file.runs.empty() ? 2 : file.runs.back().line + 1),
                     "ends in an unfinished record: finish that sweep with --resume first");
  Part part;
  part.path = path;
  part.header = std::move(file.header);
  if (part.header.contains("shard")) {
    const json& shard = part.header["shard"];
    if (!shard.is_object() || !shard.value("index", json()).is_number_integer() ||
        !shard.value("count", json()).is_number_integer())
      throw InputError(path, "/header/shard", "expected {\"index\": i, \"count\": n}");
    part.shard_index = shard["index"].get<int>();
    part.shard_count = shard["count"].get<int>();
    if (part.shard_count < 1 || part.shard_index < 0 || part.shard_index >= part.shard_count)
      throw InputError(path, "/header/shard", "expected 0 <= index < count");
  }
  part.runs = std::move(file.runs);
  return part;
}

}  // namespace

MergeSummary merge_results(const std::vector<std::string>& inputs, const std::string& out) {
  if (inputs.empty()) throw InputError("duet merge", "", "needs at least one results file");
  std::error_code ec;
  if (std::filesystem::exists(out, ec)) throw InputError(out, "", "already exists; remove it or choose another --out");
  std::vector<Part> parts;
  for (const std::string& path : inputs) parts.push_back(read_part(path));

  // One sweep: the same header but for host, date, file spelling and shard.
  auto sweep_header = [](json h) {
    h.erase("shard");
    return comparable_header(std::move(h));
  };
  const json reference = sweep_header(parts.front().header);
  for (const Part& p : parts)
    if (sweep_header(p.header) != reference)
      throw InputError(p.path, header_difference(reference, sweep_header(p.header)),
                       "differs from " + parts.front().path + ": not a shard of the same sweep");

  // Shards: one file per index of one count.
  const int count = parts.front().shard_count;
  std::map<int, const Part*> by_index;
  for (const Part& p : parts) {
    if (p.shard_count != count)
      throw InputError(p.path, "/header/shard", "is of " + std::to_string(p.shard_count) + " shards, " +
                                                    parts.front().path + " of " + std::to_string(count));
    if (by_index.count(p.shard_index))
      throw InputError(p.path, "/header/shard/index", "shard " + std::to_string(p.shard_index) + " is also " +
                                                          by_index[p.shard_index]->path);
    by_index[p.shard_index] = &p;
  }
  for (int i = 0; i < count; ++i)
    if (!by_index.count(i))
      throw InputError(parts.front().path, "/header/shard/count",
                       "is " + std::to_string(count) + " but shard " + std::to_string(i) + "/" + std::to_string(count) +
                           " is not among the " + std::to_string(parts.size()) + " files given");

  // The sweep's runs in canonical order: instances as in the header's seeds, methods as given.
  const json& header = by_index.at(0)->header;
  std::vector<std::string> instances, methods;
  try {
    for (const json& s : header.at("seeds").at("instances")) instances.push_back(s.at("instance").get<std::string>());
    for (const json& m : header.at("methods")) methods.push_back(m.at("name").get<std::string>());
  } catch (const json::exception&) {
    throw InputError(by_index.at(0)->path, "/header", "lacks the seeds' instance ids or the method names");
  }
  std::map<RunKey, std::size_t> index_of;
  for (std::size_t i = 0; i < instances.size(); ++i)
    for (std::size_t m = 0; m < methods.size(); ++m)
      if (!index_of.emplace(RunKey{instances[i], methods[m]}, i * methods.size() + m).second)
        throw InputError(by_index.at(0)->path, "/header", "names run " + instances[i] + " / " + methods[m] + " twice");

  std::vector<std::string> runs(index_of.size());
  std::vector<std::string> where(index_of.size());
  MergeSummary summary;
  for (const Part& p : parts)
    for (const ResultsFile::Run& run : p.runs) {
      const json& record = run.record;
      const RunKey key{record["instance"].get<std::string>(), record["method"].get<std::string>()};
      const std::string at = "/line/" + std::to_string(run.line);
      const auto it = index_of.find(key);
      if (it == index_of.end())
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " is not in the sweep's header");
      if (static_cast<int>(it->second % static_cast<std::size_t>(count)) != p.shard_index)
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " belongs to shard " +
                                         std::to_string(it->second % static_cast<std::size_t>(count)));
      if (!runs[it->second].empty())
        throw InputError(p.path, at, "run " + key.first + " / " + key.second + " is also in " + where[it->second]);
      if (record.value("failure", json()).is_string() &&
          record["failure"].get<std::string>().rfind("internal error", 0) == 0)
        throw InputError(p.path, at + "/failure", "is an internal error of duet: rerun that shard with --resume first");
      runs[it->second] = run.text;
      where[it->second] = p.path;
      if (!record["success"].get<bool>()) ++summary.failures;
    }
  for (std::size_t g = 0; g < runs.size(); ++g)
    if (runs[g].empty()) {
      const Part& p = *by_index.at(static_cast<int>(g % static_cast<std::size_t>(count)));
      throw InputError(p.path, "", "misses run " + instances[g / methods.size()] + " / " + methods[g % methods.size()] +
                                       ": finish that shard with --resume first");
    }

  json merged_header = header;
  merged_header.erase("shard");
  std::string text = json{{"format", kResultsFormat}, {"header", merged_header}}.dump() + "\n";
  for (const std::string& line : runs) text += line + "\n";
  write_file_atomic(out, text);
  summary.files = static_cast<int>(parts.size());
  summary.runs = static_cast<int>(runs.size());
  return summary;
}

}  // namespace duet
