#include "planners/pipeline/run_record.hpp"

namespace duet {

using nlohmann::json;

int RunRecord::switches() const {
  int count = 0;
  for (std::size_t j = 1; j < sequence.size(); ++j)
    if (sequence[j].robot != sequence[j - 1].robot) ++count;
  return count;
}

std::optional<double> RunRecord::switching_rate() const {
  if (sequence.size() < 2) return std::nullopt;
  return static_cast<double>(switches()) / static_cast<double>(sequence.size() - 1);
}

json run_record_to_json(const RunRecord& r) {
  json sequence = json::array();
  for (const Task& t : r.sequence) sequence.push_back({{"object", t.object}, {"robot", t.robot}});
  json steps = json::array();
  for (const Step& step : r.schedule.steps) {
    json s = json::array();
    for (const Action& a : step) {
      json action = {{"robot", a.robot}, {"action", action_name(a.kind)}, {"object", a.object}};
      if (a.kind == ActionKind::standby_carrying || a.kind == ActionKind::standby_empty)
        action["carrying"] = a.kind == ActionKind::standby_carrying;
      s.push_back(action);
    }
    steps.push_back(s);
  }
  const int k = r.relocated();
  json j = {{"instance", r.instance},
            {"objects", r.objects},
            {"method", r.method},
            {"success", r.success},
            {"sequence", sequence},
            {"switches", r.switches()},
            {"switching_rate", r.switching_rate() ? json(*r.switching_rate()) : json(nullptr)},
            {"relocated", k},
            {"replans", r.replans},
            {"plan_recomputations", r.plan_recomputations},
            {"steps", steps},
            {"tamp_time_s", r.tamp_time_s},
            {"tamp_time_per_task_s", k > 0 ? json(r.tamp_time_s / k) : json(nullptr)},
            {"failure", r.failure.empty() ? json(nullptr) : json(r.failure)}};
  if (r.makespan_s) {
    j["makespan_s"] = *r.makespan_s;
    j["makespan_trapezoid_s"] = *r.makespan_trapezoid_s;
    j["step_durations_s"] = r.step_durations_s;
  }
  if (r.motion) {
    j["motion_queries"] = r.motion_queries;
    j["replan_causes"] = r.replan_causes;
    json log = json::array();
    for (const ReplanEntry& e : r.replan_log) {
      json objects = json::object();
      for (const auto& [id, n] : e.objects) objects[std::to_string(id)] = n;
      json collisions = e.collisions;
      collisions["objects"] = objects;
      log.push_back({{"step", e.step}, {"robot", e.robot}, {"object", e.object}, {"x", e.x}, {"y", e.y}, {"r", e.r},
                     {"cause", e.cause}, {"solutions", e.solutions}, {"collisions", collisions}});
    }
    j["replan_log"] = log;
    j["task_planning_time_s"] = r.task_planning_time_s;
    j["motion_planning_time_s"] = r.motion_planning_time_s;
    j["timing_time_s"] = r.timing_time_s;
  }
  return j;
}

bool is_timing_key(const std::string& key) {
  auto ends_with = [&](std::string_view suffix) {
    return key.size() >= suffix.size() && key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  return ends_with("_time_s") || ends_with("_time_per_task_s");
}

json without_timing(json j) {
  if (j.is_object()) {
    json out = json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& key = it.key();
      if (is_timing_key(key)) continue;
      out[key] = without_timing(it.value());
    }
    return out;
  }
  if (j.is_array()) {
    json out = json::array();
    for (auto& v : j) out.push_back(without_timing(v));
    return out;
  }
  return j;
}

}  // namespace duet
