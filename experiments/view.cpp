#include "experiments/view.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <set>
#include <utility>

#include "core/json_io.hpp"
#include "core/panda.hpp"
#include "core/random.hpp"
#include "core/tgraph.hpp"
#include "experiments/build_info.hpp"
#include "experiments/results_file.hpp"
#include "experiments/sweep.hpp"
#include "experiments/trajectory.hpp"
#include "experiments/view_assets.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/pipeline/pipeline.hpp"

namespace duet {

using nlohmann::json;

namespace {

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json vec(const Vec3& v) { return json::array({v.x, v.y, v.z}); }

// Joint values to a micro-radian and times to a microsecond: the page stays
// small (a 10 ms sample rate) and the hand moves by well under a millimetre.
// To 1e-6; values this far from any joint angle or time are refused before (view_data).
double rounded(double v) { return std::abs(v) < 1e9 ? std::round(v * 1e6) / 1e6 : v; }

// The Panda model the page poses arms with: the same numbers as core/panda.
json panda_model() {
  json dh = json::array();
  for (const panda::DhRow& row : panda::kDh) dh.push_back({{"a", row.a}, {"d", row.d}, {"alpha", row.alpha}});
  json capsules = json::array(), fingers = json::array();
  for (const panda::Capsule& c : panda::capsules())
    capsules.push_back({{"link", c.link}, {"a", vec(c.a)}, {"b", vec(c.b)}, {"radius", c.radius}});
  for (const panda::Box& b : panda::finger_boxes())
    fingers.push_back({{"link", b.link}, {"centre", vec(b.centre)}, {"size", vec(b.size)}});
  return {{"dh", dh}, {"flange_d", panda::kFlangeD}, {"hand_yaw", panda::kHandYaw}, {"tcp_z", panda::kTcpZ},
          {"capsules", capsules}, {"fingers", fingers}, {"lower", panda::kLower}, {"upper", panda::kUpper}};
}

json scene_data(const Scene& scene) {
  json robots = json::array(), tables = json::array();
  for (const RobotSetup& r : scene.robots) {
    json slots = json::array();
    for (const Vec3& p : r.place_slots) slots.push_back(vec(p));
    robots.push_back({{"id", r.id}, {"base", vec(r.base)}, {"base_yaw", r.base_yaw}, {"node", {r.node.x, r.node.y}},
                      {"standby", r.standby}, {"place_slots", slots}});
  }
  for (const PlaceTable& t : place_tables(scene)) tables.push_back({{"robot", t.robot}, {"lo", vec(t.lo)}, {"hi", vec(t.hi)}});
  const Shelf& s = scene.shelf;
  return {{"name", scene.name},
          {"shelf", {{"width", s.width}, {"depth", s.depth}, {"height", s.height}, {"wall", s.wall}}},
          {"robots", robots},
          {"tables", tables}};
}

// Each robot's T-graph in the initial state (an edge when it is free either
// way, as duet show draws it) and its plan O_R^i (paper §IV-A).
json tgraph_data(const Scene& scene, const Instance& instance) {
  const Clutter clutter(instance, scene);
  json out = json::array();
  for (int r = 1; r <= scene.robot_count(); ++r) {
    const TGraph graph(clutter, r, ObjectSet{}, ObjectSet{});
    json nodes = json::array(), edges = json::array(), plan = json::array();
    const auto& all = graph.nodes();
    for (const TGraphNode& n : all) nodes.push_back({{"object", n.object}, {"x", n.position.x}, {"y", n.position.y}});
    for (std::size_t u = 0; u < all.size(); ++u)
      for (std::size_t v = u + 1; v < all.size(); ++v)
        if (graph.adjacent(static_cast<int>(u), static_cast<int>(v)) || graph.adjacent(static_cast<int>(v), static_cast<int>(u)))
          edges.push_back({u, v});
    if (const auto p = graph.plan(instance.target))
      for (int o : p->objects) plan.push_back(o);
    out.push_back({{"robot", r}, {"nodes", nodes}, {"edges", edges}, {"plan", plan}});
  }
  return out;
}

// Replaces every "@KEY@" of the template by its text, in one pass.
std::string fill(std::string_view page, const std::vector<std::pair<std::string, std::string_view>>& parts) {
  std::string out;
  out.reserve(page.size() + 4 * 1024 * 1024);
  for (std::size_t at = 0;;) {
    const std::size_t open = page.find('@', at);
    if (open == std::string_view::npos) return out.append(page.substr(at));
    const std::size_t close = page.find('@', open + 1);
    const auto part = close == std::string_view::npos ? parts.end()
                                                      : std::find_if(parts.begin(), parts.end(), [&](const auto& p) {
                                                          return p.first == page.substr(open + 1, close - open - 1);
                                                        });
    if (part == parts.end()) {
      out.append(page.substr(at, open + 1 - at));
      at = open + 1;
      continue;
    }
    out.append(page.substr(at, open - at)).append(part->second);
    at = close + 1;
  }
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

// Where two run records differ (their timing fields aside), or "".
std::string record_difference(const json& a, const json& b) {
  const json x = without_timing(a), y = without_timing(b);
  std::set<std::string> keys;
  for (const auto& [k, v] : x.items()) keys.insert(k);
  for (const auto& [k, v] : y.items()) keys.insert(k);
  for (const std::string& k : keys)
    if (!x.contains(k) || !y.contains(k) || x[k] != y[k]) return "/" + k;
  return "";
}

}  // namespace

json view_data(const json& trajectory, const std::string& file) {
  const JsonCursor c(trajectory, file);
  if (!c.value().is_object()) c.fail("expected a duet.trajectory/2 object");
  if (c.at("format").string() != "duet.trajectory/2")
    c.at("format").fail("expected \"duet.trajectory/2\" (a trajectory file of duet run --trajectories)");
  const Scene scene = scene_from_json(c.at("scene"));
  const int robots = scene.robot_count();
  Instance instance;
  instance.id = c.at("instance").string();
  const JsonCursor objects = c.at("objects");
  const std::size_t n = objects.array_size();
  if (n == 0 || n > static_cast<std::size_t>(kMaxObjects))
    objects.fail("expected 1 to " + std::to_string(kMaxObjects) + " objects, found " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const JsonCursor o = objects.at(i);
    Object obj;
    obj.id = static_cast<int>(o.at("id").integer(static_cast<std::int64_t>(i), static_cast<std::int64_t>(i)));
    obj.x = o.at("x").number();
    obj.y = o.at("y").number();
    obj.r = o.at("r").positive();
    obj.h = o.at("h").positive();
    instance.objects.push_back(obj);
  }
  const auto last_object = static_cast<std::int64_t>(n) - 1;
  instance.target = static_cast<int>(c.at("target").integer(0, last_object));
  const std::string method = c.at("method").string();
  const bool success = c.at("success").boolean();

  json steps = json::array();
  const JsonCursor all = c.at("steps");
  const std::size_t columns = 1 + static_cast<std::size_t>(kJoints * robots);
  for (std::size_t k = 0; k < all.array_size(); ++k) {
    const JsonCursor s = all.at(k);
    json actions = json::array();
    const JsonCursor acts = s.at("actions");
    for (std::size_t i = 0; i < acts.array_size(); ++i) {
      const JsonCursor a = acts.at(i);
      const int robot = static_cast<int>(a.at("robot").integer(1, robots));
      const std::string kind = a.at("action").string();
      if (kind != "pick" && kind != "standby" && kind != "place")
        a.at("action").fail("expected \"pick\", \"standby\" or \"place\", found \"" + kind + "\"");
      json action = {{"robot", robot}, {"action", kind}, {"object", a.at("object").integer(0, last_object)}};
      if (kind == "standby") action["carrying"] = a.at("carrying").boolean();
      if (kind == "place") {
        const auto slots = static_cast<std::int64_t>(scene.robot(robot).place_slots.size());
        action["slot"] = a.at("slot").integer(0, slots - 1);
      }
      actions.push_back(action);
    }
    json carrying = json::object();
    for (int r = 1; r <= robots; ++r) {
      const JsonCursor h = s.at("carrying").at(std::to_string(r));
      carrying[std::to_string(r)] = h.value().is_null() ? json(nullptr) : json(h.integer(0, last_object));
    }
    const double duration = s.at("duration_s").non_negative();
    json samples = json::array();
    const JsonCursor rows = s.at("samples");
    if (rows.array_size() == 0) rows.fail("expected at least one sample");
    double previous = 0.0;
    for (std::size_t i = 0; i < rows.array_size(); ++i) {
      const JsonCursor row = rows.at(i);
      if (row.array_size() != columns)
        row.fail("expected " + std::to_string(columns) + " numbers (t and " + std::to_string(kJoints) + " joints of " +
                 std::to_string(robots) + " robots)");
      json out = json::array();
      for (std::size_t j = 0; j < columns; ++j) {
        const double v = row.at(j).number();
        if (j > 0 && std::abs(v) > 100.0) row.at(j).fail("is not a joint angle (more than 100 rad)");
        out.push_back(rounded(v));
      }
      const double t = row.at(0).number();
      if (t < previous || t > duration + 1e-9)
        row.at(0).fail("expected a time from the previous sample's to the step's duration_s (" + std::to_string(duration) + ")");
      previous = t;
      samples.push_back(std::move(out));
    }
    // Coordinated scenes: each moving arm's own duration and start delay (DESIGN §8).
    json arms = json::array();
    if (s.has("arms")) {
      const JsonCursor list = s.at("arms");
      for (std::size_t i = 0; i < list.array_size(); ++i) {
        const JsonCursor a = list.at(i);
        const double own = a.at("duration_s").non_negative(), delay = a.at("delay_s").non_negative();
        if (delay + own > duration + 1e-9) a.fail("ends after the step's duration_s (" + std::to_string(duration) + ")");
        arms.push_back({{"robot", a.at("robot").integer(1, robots)}, {"duration_s", own}, {"delay_s", delay}});
      }
    }
    steps.push_back({{"actions", actions}, {"carrying", carrying}, {"duration_s", duration}, {"samples", samples},
                     {"arms", arms}});
  }

  json objs = json::array();
  for (const Object& o : instance.objects) objs.push_back({{"id", o.id}, {"x", o.x}, {"y", o.y}, {"r", o.r}, {"h", o.h}});
  json run = {{"instance", instance.id}, {"method", method}, {"success", success}};
  if (c.has("makespan_s")) run["makespan_s"] = c.at("makespan_s").non_negative();
  return {{"format", "duet.view/1"}, {"run", run},         {"scene", scene_data(scene)}, {"objects", objs},
          {"target", instance.target}, {"panda", panda_model()}, {"steps", steps},
          {"tgraph", tgraph_data(scene, instance)}};
}

const ReplanEntry& failed_pick_entry(const RunRecord& record, int index, const std::string& file,
                                     const std::string& pointer) {
  const auto n = static_cast<int>(record.replan_log.size());
  if (n == 0)
    throw InputError(file, pointer + "/replan_log",
                     "is empty: the run of " + record.method + " on " + record.instance + " has no replan to show");
  if (index < 0 || index >= n)
    throw InputError(file, pointer + "/replan_log",
                     "has no entry " + std::to_string(index) + " (--replan takes 0 to " + std::to_string(n - 1) + ")");
  const ReplanEntry& e = record.replan_log[static_cast<std::size_t>(index)];
  if (!e.nearest) {
    std::string why = "cause \"" + std::string(replan_cause_name(e.cause)) + "\"";
    if (e.cause == ReplanCause::collision) why += ", from a build that did not record it";
    throw InputError(file, pointer + "/replan_log/" + std::to_string(index),
                     "has no nearest colliding solution (" + why + ")");
  }
  return e;
}

json failed_pick_data(json data, const ReplanEntry& e, int index, const std::string& file, const std::string& pointer) {
  if (!e.nearest) throw InputError(file, pointer, "has no nearest colliding solution");
  const auto robots = static_cast<int>(data.at("scene").at("robots").size());
  if (e.robot < 1 || e.robot > robots)
    throw InputError(file, pointer + "/robot",
                     "is " + std::to_string(e.robot) + ", but the scene has " + std::to_string(robots) + " robots");
  if (e.object < 0 || e.object >= static_cast<int>(data.at("objects").size()))
    throw InputError(file, pointer + "/object", "is not an object of the instance");
  // The scene when the step was planned: after the steps executed before it.
  json& steps = data.at("steps");
  if (e.step < 0 || static_cast<std::size_t>(e.step) > steps.size())
    throw InputError(file, pointer + "/step",
                     "is " + std::to_string(e.step) + ", but the re-run executed " + std::to_string(steps.size()) +
                         " steps (it differs from the record)");
  steps.erase(steps.begin() + e.step, steps.end());
  // The atlas, most solutions first (ties by name), and the nearest contact split into PIECE / WHAT.
  std::vector<std::pair<std::string, int>> atlas(e.contacts.begin(), e.contacts.end());
  std::stable_sort(atlas.begin(), atlas.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  json top = json::array();
  int colliding = 0;
  for (const auto& [what, n] : atlas) colliding += n;
  for (std::size_t i = 0; i < atlas.size() && i < 5; ++i) top.push_back({atlas[i].first, atlas[i].second});
  const std::string& contact = e.nearest_contact;
  const std::size_t cut = contact.find(" / ");
  const std::string piece = cut == std::string::npos ? "" : contact.substr(0, cut);
  const std::string touches = cut == std::string::npos ? "" : contact.substr(cut + 3);
  const std::string caption = "robot " + std::to_string(e.robot) + " cannot pick object " + std::to_string(e.object) +
                              " (step " + std::to_string(e.step) + "): " + std::to_string(e.solutions) + " IK solution" +
                              (e.solutions == 1 ? ", colliding" : "s, all colliding") + "; the nearest touches: " +
                              (contact.empty() ? "(not recorded)" : contact);
  data["failure"] = {{"replan", index},
                     {"step", e.step},
                     {"robot", e.robot},
                     {"object", e.object},
                     {"cause", replan_cause_name(e.cause)},
                     {"solutions", e.solutions},
                     {"colliding", colliding},
                     {"contact_kinds", atlas.size()},
                     {"contacts", top},
                     {"nearest", {{"q", *e.nearest}, {"contact", contact}}},
                     {"piece", piece},
                     {"touches", touches},
                     {"caption", caption}};
  return data;
}

std::string render_view_page(const json& data) {
  // '<' appears in JSON only inside strings, where \u003c means the same: no
  // "</script>" or "<!--" can end the data block early.
  if (const std::string at = non_finite_at(data); !at.empty())
    throw std::logic_error("a non-finite number would be written (as null) into the page at " + at);
  std::string text = data.dump();
  std::string safe;
  safe.reserve(text.size());
  for (char ch : text) {
    if (ch == '<') safe += "\\u003c";
    else safe += ch;
  }
  const json& run = data.at("run");
  std::string title = "duet view: " + run.at("method").get<std::string>() + " on " + run.at("instance").get<std::string>();
  if (data.contains("failure"))
    title += ", replan " + std::to_string(data["failure"].at("replan").get<int>()) + " (a failed pick)";
  const std::string escaped = html_escape(title);
  return fill(view_assets::page_html(), {{"TITLE", escaped},
                                         {"CSS", view_assets::viewer_css()},
                                         {"THREE", view_assets::three_js()},
                                         {"ORBIT", view_assets::orbit_controls_js()},
                                         {"DATA", safe},
                                         {"VIEWER", view_assets::viewer_js()}});
}

json rerun_trajectory(const std::string& instances, const std::string& results, const std::string& instance,
                      const std::string& method, std::string* difference,
                      const std::function<void(const ResultsLine&)>& check) {
  const InstanceSet set = load_instances(instances);
  const ResultsFile file = read_results_file(results);
  if (!file.header) throw InputError(results, "", "has no header (a sweep killed before it wrote one)");
  const ResultsHeader& h = *file.header;
  if (hash_name(instances_to_json(set).dump()) != h.instances.digest)
    throw InputError(instances, "", "is not the instance set of " + results + " (its digest differs from /header/instances/digest)");
  if (motion_mode(h.motion) == MotionMode::none)
    throw InputError(results, "/header/motion", "is \"none\": task-level runs have no trajectories (view needs a run with motion)");
  const auto m = std::find_if(h.methods.begin(), h.methods.end(), [&](const auto& x) { return x.name == method; });
  if (m == h.methods.end()) {
    std::string names;
    for (const auto& x : h.methods) names += (names.empty() ? "" : ", ") + x.name;
    throw InputError("--method", "", "no method \"" + method + "\" in " + results + " (it has " + names + ")");
  }
  if (!find_allocator(method)) throw InputError("--method", "", "method \"" + method + "\" is not known to this build");
  const auto inst = std::find_if(set.instances.begin(), set.instances.end(), [&](const Instance& i) { return i.id == instance; });
  if (inst == set.instances.end()) throw InputError("--instance", "", "no instance \"" + instance + "\" in " + instances);
  const auto stored = std::find_if(file.runs.begin(), file.runs.end(), [&](const ResultsLine& l) {
    return l.record.instance == instance && l.record.method == method;
  });
  if (stored == file.runs.end())
    throw InputError(results, "", "has no run of " + method + " on " + instance + " (an unfinished sweep?)");
  if (check) check(*stored);

  // The run's options as its header records them.
  SweepOptions options;
  options.instances_path = instances;
  options.methods = {method};
  options.motion = h.motion;
  options.run.time_limit_s = h.time_limit_s;
  options.run.max_replans = h.max_replans;
  std::vector<std::string> assignments;
  for (const auto& [key, value] : m->parameters.items()) assignments.push_back(method + "." + key + "=" + value.dump());
  if (h.planner.is_object() && h.planner.contains("parameters"))
    for (const auto& [key, value] : h.planner["parameters"].items()) assignments.push_back(h.motion + "." + key + "=" + value.dump());
  try {
    set_parameters(options, assignments);
  } catch (const InputError& e) {
    throw InputError(results, "/header", "its parameters do not apply to this build: " + e.message());
  }
  RunOptions run = options.run;
  run.motion = MotionMode::planned;
  run.planner.planner = h.motion;
  run.keep_motions = true;
  const RunRecord record = run_pipeline(set.scene, *inst, method, run);
  if (difference) {
    *difference = record_difference(run_record_to_json(record), json::parse(stored->text));
    if (!difference->empty() && h.build.is_object() && h.build.value("commit", "") != build_info().value("commit", ""))
      *difference += " (the results were made by commit " + h.build.value("commit", std::string("?")) + ")";
  }
  return trajectory_to_json(record, set.scene, *inst);
}

std::string write_view_page(const ViewOptions& options) {
  std::string note;
  json trajectory;
  std::string source = options.trajectory;
  std::optional<ReplanEntry> failed;  // --replan: the stored entry, and its pointer
  std::string failed_at;
  if (!options.trajectory.empty()) {
    trajectory = read_json_file(options.trajectory, FileKind::trajectory);
  } else {
    std::string difference;
    const auto check = [&](const ResultsLine& stored) {
      if (!options.replan) return;
      const std::string record = "/line/" + std::to_string(stored.line);
      failed = failed_pick_entry(stored.record, *options.replan, options.results, record);
      failed_at = record + "/replan_log/" + std::to_string(*options.replan);
    };
    trajectory =
        rerun_trajectory(options.instances, options.results, options.instance, options.method, &difference, check);
    source = options.results;
    if (!difference.empty())
      note = "the re-run differs from its record in " + options.results + " at " + difference +
             "; the page shows the re-run";
  }
  json data = view_data(trajectory, source);
  if (failed) data = failed_pick_data(std::move(data), *failed, *options.replan, options.results, failed_at);
  write_file_atomic(options.out, render_view_page(data));
  return note;
}

}  // namespace duet
