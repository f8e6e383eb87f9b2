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

namespace {

// The record's keys: [name, when], in the order written below.
const json& record_keys() {
  static const json keys = json::parse(R"([
    ["instance", "always"], ["objects", "always"], ["method", "always"], ["success", "always"],
    ["sequence", "always"], ["switches", "always"], ["switching_rate", "always"], ["relocated", "always"],
    ["replans", "always"], ["plan_recomputations", "always"], ["steps", "always"], ["tamp_time_s", "always"],
    ["tamp_time_per_task_s", "always"], ["failure", "always"],
    ["makespan_s", "makespan"], ["makespan_trapezoid_s", "makespan"], ["step_durations_s", "makespan"], ["step_arms", "coordinated"],
    ["motion_queries", "motion"], ["replan_causes", "motion"], ["replan_log", "motion"],
    ["task_planning_time_s", "motion"], ["motion_planning_time_s", "motion"], ["timing_time_s", "motion"]
  ])");
  return keys;
}

ActionKind action_kind(const JsonCursor& a) {
  const std::string name = a.at("action").string();
  if (name == "pick") return ActionKind::pick;
  if (name == "place") return ActionKind::place;
  if (name == "standby") return a.at("carrying").boolean() ? ActionKind::standby_carrying : ActionKind::standby_empty;
  a.at("action").fail("expected \"pick\", \"standby\" or \"place\"");
}

}  // namespace

json run_record_keys() { return record_keys(); }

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
            {"failure", r.failure ? json(failure_text(r.failure)) : json(nullptr)}};
  if (r.makespan_s) {
    j["makespan_s"] = *r.makespan_s;
    j["makespan_trapezoid_s"] = *r.makespan_trapezoid_s;
    j["step_durations_s"] = r.step_durations_s;
    if (r.coordinated) {
      json steps_arms = json::array();
      for (const StepTiming& st : r.step_arms) {
        json arms = json::array();
        for (const ArmTiming& a : st.arms)
          arms.push_back({{"robot", a.robot}, {"duration_s", a.duration_s}, {"delay_s", a.delay_s}});
        steps_arms.push_back({{"arms", arms}, {"sequential", st.sequential}});
      }
      j["step_arms"] = steps_arms;
    }
  }
  if (r.motion == MotionMode::planned) {
    j["motion_queries"] = r.motion_queries;
    json causes = json::object();
    for (const auto& [cause, n] : r.replan_causes) causes[std::string(replan_cause_name(cause))] = n;
    j["replan_causes"] = causes;
    json log = json::array();
    for (const ReplanEntry& e : r.replan_log) {
      json objects = json::object();
      for (const auto& [id, n] : e.objects) objects[std::to_string(id)] = n;
      json collisions = json::object();
      for (const auto& [blocker, n] : e.collisions) collisions[std::string(blocker_name(blocker))] = n;
      collisions["objects"] = objects;
      log.push_back({{"step", e.step}, {"robot", e.robot}, {"object", e.object}, {"x", e.x}, {"y", e.y}, {"r", e.r},
                     {"cause", replan_cause_name(e.cause)}, {"solutions", e.solutions}, {"collisions", collisions}});
      // The failure atlas (a collision replan's): written only when there is one.
      if (!e.contacts.empty()) log.back()["contacts"] = e.contacts;
      if (e.nearest) log.back()["nearest"] = {{"q", *e.nearest}, {"contact", e.nearest_contact}};
    }
    j["replan_log"] = log;
    j["task_planning_time_s"] = r.task_planning_time_s;
    j["motion_planning_time_s"] = r.motion_planning_time_s;
    j["timing_time_s"] = r.timing_time_s;
  }
  return j;
}

RunRecord run_record_from_json(const JsonCursor& c) {
  if (!c.value().is_object()) c.fail("expected a run record (a JSON object)");
  for (auto it = c.value().begin(); it != c.value().end(); ++it) {
    bool known = false;
    for (const json& k : record_keys()) known = known || k[0] == it.key();
    if (!known) c.at(it.key()).fail("is not a field of a run record");
  }
  RunRecord r;
  r.instance = c.at("instance").string();
  r.objects = static_cast<int>(c.at("objects").integer(0, 1 << 20));
  r.method = c.at("method").string();
  r.success = c.at("success").boolean();
  const JsonCursor seq = c.at("sequence");
  for (std::size_t i = 0; i < seq.array_size(); ++i)
    r.sequence.push_back(Task{static_cast<int>(seq.at(i).at("object").integer(0, r.objects - 1)),
                              static_cast<int>(seq.at(i).at("robot").integer(1, 1 << 10))});
  r.replans = static_cast<int>(c.at("replans").integer(0, 1 << 30));
  r.plan_recomputations = static_cast<int>(c.at("plan_recomputations").integer(0, 1 << 30));
  const JsonCursor steps = c.at("steps");
  for (std::size_t s = 0; s < steps.array_size(); ++s) {
    Step step;
    for (std::size_t k = 0; k < steps.at(s).array_size(); ++k) {
      const JsonCursor a = steps.at(s).at(k);
      Action action{static_cast<int>(a.at("robot").integer(1, 1 << 10)), action_kind(a),
                    static_cast<int>(a.at("object").integer(0, r.objects - 1)), -1};
      for (std::size_t t = 0; t < r.sequence.size(); ++t)
        if (r.sequence[t].object == action.object) action.task = static_cast<int>(t);
      step.push_back(action);
    }
    r.schedule.steps.push_back(std::move(step));
  }
  r.tamp_time_s = c.at("tamp_time_s").non_negative();
  if (!c.at("failure").value().is_null()) {
    const std::optional<RunFailure> failure = parse_failure(c.at("failure").string());
    if (!failure || !*failure) c.at("failure").fail("is not a failure duet writes");
    r.failure = *failure;
  }
  if (c.has("makespan_s")) {
    r.makespan_s = c.at("makespan_s").non_negative();
    r.makespan_trapezoid_s = c.at("makespan_trapezoid_s").non_negative();
    const JsonCursor d = c.at("step_durations_s");
    for (std::size_t s = 0; s < d.array_size(); ++s) r.step_durations_s.push_back(d.at(s).non_negative());
    if (c.has("step_arms")) {
      r.coordinated = true;
      const JsonCursor sa = c.at("step_arms");
      if (sa.array_size() != r.step_durations_s.size()) sa.fail("expected one entry per step duration");
      for (std::size_t s = 0; s < sa.array_size(); ++s) {
        StepTiming st;
        const JsonCursor arms = sa.at(s).at("arms");
        for (std::size_t k = 0; k < arms.array_size(); ++k) {
          const JsonCursor a = arms.at(k);
          st.arms.push_back(ArmTiming{static_cast<int>(a.at("robot").integer(1, 1 << 10)), a.at("duration_s").non_negative(),
                                      a.at("delay_s").non_negative()});
        }
        st.sequential = sa.at(s).at("sequential").boolean();
        r.step_arms.push_back(std::move(st));
      }
    }
  }
  if (c.has("motion_queries")) {
    r.motion = MotionMode::planned;
    r.motion_queries = static_cast<int>(c.at("motion_queries").integer(0, 1 << 30));
    const JsonCursor causes = c.at("replan_causes");
    if (!causes.value().is_object()) causes.fail("expected an object");
    for (auto it = causes.value().begin(); it != causes.value().end(); ++it) {
      const auto cause = parse_replan_cause(it.key());
      if (!cause) causes.at(it.key()).fail("is not a replan cause");
      r.replan_causes[*cause] = static_cast<int>(causes.at(it.key()).integer(0, 1 << 30));
    }
    const JsonCursor log = c.at("replan_log");
    for (std::size_t i = 0; i < log.array_size(); ++i) {
      const JsonCursor e = log.at(i);
      ReplanEntry entry;
      entry.step = static_cast<int>(e.at("step").integer(0, 1 << 30));
      entry.robot = static_cast<int>(e.at("robot").integer(1, 1 << 10));
      entry.object = static_cast<int>(e.at("object").integer(0, r.objects - 1));
      entry.x = e.at("x").number();
      entry.y = e.at("y").number();
      entry.r = e.at("r").number();
      const auto cause = parse_replan_cause(e.at("cause").string());
      if (!cause) e.at("cause").fail("is not a replan cause");
      entry.cause = *cause;
      entry.solutions = static_cast<int>(e.at("solutions").integer(0, 1 << 30));
      const JsonCursor col = e.at("collisions");
      if (!col.value().is_object()) col.fail("expected an object");
      for (auto it = col.value().begin(); it != col.value().end(); ++it) {
        if (it.key() == "objects") {
          const JsonCursor objects = col.at("objects");
          if (!objects.value().is_object()) objects.fail("expected an object");
          for (auto o = objects.value().begin(); o != objects.value().end(); ++o) {
            const std::string& id = o.key();
            if (id.empty() || id.size() > 6 || id.find_first_not_of("0123456789") != std::string::npos)
              objects.at(id).fail("is not an object id");
            entry.objects[std::stoi(id)] = static_cast<int>(objects.at(id).integer(0, 1 << 30));
          }
          continue;
        }
        const auto blocker = parse_blocker(it.key());
        if (!blocker) col.at(it.key()).fail("is not a blocker (shelf, other_arm, self, objects)");
        entry.collisions[*blocker] = static_cast<int>(col.at(it.key()).integer(0, 1 << 30));
      }
      if (e.has("contacts")) {
        const JsonCursor atlas = e.at("contacts");
        if (!atlas.value().is_object()) atlas.fail("expected an object of contacts and counts");
        for (auto it = atlas.value().begin(); it != atlas.value().end(); ++it) {
          if (it.key().find(" / ") == std::string::npos || it.key().size() > 80)
            atlas.at(it.key()).fail("is not a contact (\"PIECE / WHAT\")");
          entry.contacts[it.key()] = static_cast<int>(atlas.at(it.key()).integer(1, 1 << 30));
        }
      }
      if (e.has("nearest")) {
        const JsonCursor nearest = e.at("nearest");
        const JsonCursor q = nearest.at("q");
        if (q.array_size() != kJoints) q.fail("expected " + std::to_string(kJoints) + " joint values");
        JointVector joints{};
        for (std::size_t j = 0; j < kJoints; ++j) {
          joints[j] = q.at(j).number();
          if (std::abs(joints[j]) > 10.0) q.at(j).fail("is not a joint value (|q| <= 10 rad)");
        }
        entry.nearest = joints;
        entry.nearest_contact = nearest.at("contact").string();
      }
      r.replan_log.push_back(std::move(entry));
    }
    r.task_planning_time_s = c.at("task_planning_time_s").non_negative();
    r.motion_planning_time_s = c.at("motion_planning_time_s").non_negative();
    r.timing_time_s = c.at("timing_time_s").non_negative();
  }
  // The derived fields agree with what they derive from.
  if (c.at("relocated").integer(0, 1 << 30) != r.relocated()) c.at("relocated").fail("differs from the sequence's length");
  if (c.at("switches").integer(0, 1 << 30) != r.switches()) c.at("switches").fail("differs from the sequence's switches");
  return r;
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
