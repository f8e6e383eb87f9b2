#include "experiments/results_file.hpp"

#include <fcntl.h>
#include <unistd.h>

namespace duet {

using nlohmann::json;

namespace {

constexpr const char* kRunSeedRule = "derive_seed(instance seed, fnv1a64(method))";
constexpr const char* kBuildKeys[] = {"duet", "commit", "compiler", "libraries"};

// Opens a results file for writing without following a symlink at its name
// (O_NOFOLLOW): `flags` is O_CREAT | O_EXCL (a new file), O_TRUNC (an empty
// file started afresh) or O_APPEND (resume).  nullptr on failure.
std::FILE* open_results_file(const std::string& path, int flags, const char* mode) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC | flags, 0666);
  if (fd < 0) return nullptr;
  std::FILE* file = ::fdopen(fd, mode);
  if (!file) ::close(fd);
  return file;
}

std::string header_line(const ResultsHeader& header) {
  return json{{"format", kResultsFormat}, {"header", results_header_to_json(header)}}.dump() + "\n";
}

}  // namespace

std::vector<std::string> ResultsHeader::method_names() const {
  std::vector<std::string> names;
  for (const Method& m : methods) names.push_back(m.name);
  return names;
}

std::vector<std::string> ResultsHeader::instance_ids() const {
  std::vector<std::string> ids;
  for (const auto& [id, seed] : seeds) ids.push_back(id);
  return ids;
}

json results_header_to_json(const ResultsHeader& h) {
  json methods = json::array();
  for (const ResultsHeader::Method& m : h.methods)
    methods.push_back({{"name", m.name}, {"label", m.label}, {"offline", m.offline}, {"parameters", m.parameters}});
  json seeds = json::array();
  for (const auto& [id, seed] : h.seeds) seeds.push_back({{"instance", id}, {"seed", seed}});
  json parameters = {{"motion", h.motion}, {"time_limit_s", h.time_limit_s}, {"max_replans", h.max_replans}};
  if (!h.planner.is_null()) parameters["planner"] = h.planner;
  json j = {{"scene", scene_to_json(h.scene)},
            {"instances", {{"file", h.instances.file},
                           {"count", h.instances.count},
                           {"digest", h.instances.digest},
                           {"generator", {{"seed", h.instances.generator.seed},
                                          {"objects", h.instances.generator.objects},
                                          {"count", h.instances.generator.count}}}}},
            {"methods", methods},
            {"parameters", parameters},
            {"seeds", {{"generator", h.generator_seed}, {"instances", seeds}, {"runs", kRunSeedRule}}}};
  if (h.shard.count > 1) j["shard"] = {{"index", h.shard.index}, {"count", h.shard.count}};
  for (const char* key : kBuildKeys)
    if (h.build.contains(key)) j[key] = h.build[key];
  j["host"] = h.host;
  j["date"] = h.date;
  return j;
}

ResultsHeader results_header_from_json(const JsonCursor& c) {
  if (!c.value().is_object()) c.fail("expected the header object");
  ResultsHeader h;
  h.scene = scene_from_json(c.at("scene"));
  const JsonCursor inst = c.at("instances");
  h.instances.file = inst.at("file").string();
  h.instances.count = static_cast<std::size_t>(inst.at("count").integer(0, 1 << 30));
  h.instances.digest = inst.at("digest").unsigned_integer();
  const JsonCursor gen = inst.at("generator");
  h.instances.generator.seed = gen.at("seed").unsigned_integer();
  h.instances.generator.objects = static_cast<int>(gen.at("objects").integer(0, 1 << 20));
  h.instances.generator.count = static_cast<int>(gen.at("count").integer(0, 1 << 30));
  const JsonCursor methods = c.at("methods");
  for (std::size_t i = 0; i < methods.array_size(); ++i) {
    const JsonCursor m = methods.at(i);
    ResultsHeader::Method method{m.at("name").string(), m.at("label").string(), m.at("offline").boolean(),
                                 json::object()};
    if (m.has("parameters")) {
      if (!m.at("parameters").value().is_object()) m.at("parameters").fail("expected an object");
      method.parameters = m.at("parameters").value();
    }
    h.methods.push_back(std::move(method));
  }
  if (h.methods.empty()) methods.fail("expected at least one method");
  const JsonCursor p = c.at("parameters");
  h.motion = p.at("motion").string();
  h.time_limit_s = p.at("time_limit_s").positive();
  h.max_replans = static_cast<int>(p.at("max_replans").integer(0, 1 << 30));
  if (p.has("planner")) {
    if (!p.at("planner").value().is_object()) p.at("planner").fail("expected an object");
    h.planner = p.at("planner").value();
  }
  const JsonCursor seeds = c.at("seeds");
  h.generator_seed = seeds.at("generator").unsigned_integer();
  const JsonCursor list = seeds.at("instances");
  for (std::size_t i = 0; i < list.array_size(); ++i)
    h.seeds.emplace_back(list.at(i).at("instance").string(), list.at(i).at("seed").unsigned_integer());
  if (c.has("shard")) {
    const JsonCursor shard = c.at("shard");
    h.shard.count = static_cast<int>(shard.at("count").integer(1, 1 << 20));
    h.shard.index = static_cast<int>(shard.at("index").integer(0, h.shard.count - 1));
  }
  h.build = json::object();
  for (const char* key : kBuildKeys)
    if (c.has(key)) h.build[key] = c.at(key).value();
  if (c.has("host")) h.host = c.at("host").string();
  if (c.has("date")) h.date = c.at("date").string();
  return h;
}

json results_schema() {
  json failures = json::array(), causes = json::array(), blockers = json::array();
  for (Failure f : all_failures())
    if (f != Failure::none) failures.push_back(failure_name(f));
  for (ReplanCause c : all_replan_causes()) causes.push_back(replan_cause_name(c));
  for (Blocker b : all_blockers()) blockers.push_back(blocker_name(b));
  blockers.push_back("objects");  // first contacts with present objects, by id
  ResultsHeader example;
  example.planner = json::object();
  example.shard = Shard{0, 2};
  example.build = {{"duet", ""}, {"commit", ""}, {"compiler", ""}, {"libraries", json::object()}};
  const json header = results_header_to_json(example);
  json header_keys = json::array();
  for (auto it = header.begin(); it != header.end(); ++it) header_keys.push_back(it.key());
  return {{"format", kResultsFormat},
          {"record_keys", run_record_keys()},
          {"header_keys", header_keys},
          {"failures", failures},
          {"replan_causes", causes},
          {"blockers", blockers},
          {"motion_none", kTaskLevel},
          {"actions", {"pick", "standby", "place"}}};
}

json comparable_header(const ResultsHeader& header, bool ignore_shard) {
  json j = results_header_to_json(header);
  j.erase("host");
  j.erase("date");
  j["instances"].erase("file");
  if (ignore_shard) j.erase("shard");
  return j;
}

std::string header_difference(const json& a, const json& b) {
  const json patch = json::diff(a, b);
  return patch.empty() ? "/header" : "/header" + patch[0]["path"].get<std::string>();
}

ResultsFile read_results_file(const std::string& path) {
  const std::string text = read_input_file(path, FileKind::results);
  if (text.empty()) throw InputError(path, "", "is empty");
  ResultsFile file;
  file.path = path;
  std::size_t pos = 0;
  for (int line_no = 1; pos < text.size(); ++line_no) {
    const std::size_t end = text.find('\n', pos);
    const bool complete = end != std::string::npos;
    std::string line = text.substr(pos, complete ? end - pos : std::string::npos);
    pos = complete ? end + 1 : text.size();
    const std::string where = "/line/" + std::to_string(line_no);
    json record;
    try {
      record = json::parse(line);
    } catch (const json::exception&) {
      if (!complete) {  // the line in flight when a sweep was killed (even the header)
        file.unfinished = true;
        break;
      }
      throw InputError(path, where, "not a JSON record");
    }
    if (line_no == 1) {
      if (!record.is_object() || record.value("format", "") != kResultsFormat || !record.contains("header"))
        throw InputError(path, where, "not a duet.results/1 file");
      file.header = results_header_from_json(JsonCursor(record["header"], path, where + "/header"));
      continue;
    }
    RunRecord run = run_record_from_json(JsonCursor(record, path, where));
    file.runs.push_back({line_no, std::move(line), std::move(run)});
  }
  return file;
}

bool is_internal_error(const RunRecord& record) { return record.failure.kind == Failure::internal_error; }

ResultsWriter::ResultsWriter(std::string path, std::string header_line, std::FILE* file)
    : path_(std::move(path)), header_line_(std::move(header_line)), file_(file) {}

ResultsWriter::ResultsWriter(ResultsWriter&& other) noexcept
    : path_(std::move(other.path_)), header_line_(std::move(other.header_line_)), file_(other.file_) {
  other.file_ = nullptr;
}

ResultsWriter::~ResultsWriter() {
  if (file_) std::fclose(file_);
}

ResultsWriter ResultsWriter::create(const std::string& path, const ResultsHeader& header, bool replace_empty) {
  std::FILE* file = open_results_file(path, replace_empty ? O_TRUNC : O_CREAT | O_EXCL, "wb");
  if (!file) throw InputError(path, "", "cannot be written");
  ResultsWriter writer(path, header_line(header), file);
  std::fputs(writer.header_line_.c_str(), file);
  std::fflush(file);
  return writer;
}

ResultsWriter ResultsWriter::resume(const std::string& path, const ResultsHeader& header,
                                    const std::vector<std::string>& kept_lines) {
  std::string kept = header_line(header);
  for (const std::string& line : kept_lines) kept += line + "\n";
  write_file_atomic(path, kept);
  std::FILE* file = open_results_file(path, O_APPEND, "ab");
  if (!file) throw InputError(path, "", "cannot be written");
  return ResultsWriter(path, header_line(header), file);
}

void ResultsWriter::append(const std::string& line) {
  std::fputs((line + "\n").c_str(), file_);
  std::fflush(file_);
}

void ResultsWriter::finish(const std::vector<std::string>& lines) {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::string text = header_line_;
  for (const std::string& line : lines) text += line + "\n";
  write_file_atomic(path_, text);
}

}  // namespace duet
