// Instances and instance sets as JSON, checked against their scene (core/instance_json.hpp).
#include "core/instance_json.hpp"

#include <cmath>
#include <filesystem>
#include <system_error>

#include "core/json_file.hpp"
#include "core/object_set.hpp"
#include "core/panda.hpp"
#include "core/scene_json.hpp"

namespace duet {

using nlohmann::json;

namespace {
std::string num(double v) { return written_number(v); }
std::string bound(double v) { return bound_number(v); }
}  // namespace

json instance_to_json(const Instance& inst) {
  json objects = json::array();
  for (const Object& o : inst.objects)
    objects.push_back({{"id", o.id}, {"x", o.x}, {"y", o.y}, {"r", o.r}, {"h", o.h}});
  return json{{"id", inst.id}, {"seed", inst.seed}, {"target", inst.target}, {"objects", objects}};
}

Instance instance_from_json(const JsonCursor& c, const Scene& scene) {
  Instance inst;
  inst.id = c.at("id").string();
  if (!is_safe_file_name(inst.id))
    c.at("id").fail(std::string("an instance id names files, so it must be ") + kSafeNameRule + "; found " +
                    json(inst.id).dump());
  inst.seed = c.at("seed").unsigned_integer();
  const JsonCursor objects = c.at("objects");
  const std::size_t n = objects.array_size();
  if (n < 1 || n > static_cast<std::size_t>(kMaxObjects))
    objects.fail("expected 1 to " + std::to_string(kMaxObjects) + " objects, found " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const JsonCursor oc = objects.at(i);
    Object o;
    o.id = static_cast<int>(oc.at("id").integer(0, kMaxObjects - 1));
    if (o.id != static_cast<int>(i)) oc.at("id").fail("object ids must be 0..N-1 in order");
    o.x = oc.at("x").number();
    o.y = oc.at("y").number();
    o.r = oc.at("r").positive();
    o.h = oc.at("h").positive();
    if (o.r > panda::kMaxGraspRadius)
      oc.at("r").fail("object " + std::to_string(o.id) + " does not fit the open hand: 2 x r + 2 x " +
                      num(panda::kGraspClearance) + " m clearance must be at most the Panda hand's " +
                      num(panda::kMaxOpening) + " m opening (r <= " + bound(panda::kMaxGraspRadius) + "), found " +
                      num(o.r));
    if (!inside_shelf(scene.shelf, o.centre(), o.r)) oc.fail("object is not inside the shelf");
    if (o.h > scene.shelf.height) oc.at("h").fail("object is taller than the shelf");
    for (const Object& p : inst.objects)
      if (squared_distance(o.centre(), p.centre()) < (o.r + p.r) * (o.r + p.r))
        oc.fail("object overlaps object " + std::to_string(p.id));
    // A robot node on an object would silently change every plan (DESIGN §5).
    const double clear = o.r + scene.tgraph.margin;
    for (const RobotSetup& robot : scene.robots)
      if (!(squared_distance(o.centre(), robot.node) > clear * clear))
        oc.fail("object " + std::to_string(o.id) + " is within r + tgraph.margin = " + bound(clear) + " m of robot " +
                std::to_string(robot.id) + "'s node [" + num(robot.node.x) + ", " + num(robot.node.y) +
                "]; robot nodes must be clear of objects");
    inst.objects.push_back(o);
  }
  inst.target = static_cast<int>(c.at("target").integer(0, static_cast<std::int64_t>(n) - 1));
  return inst;
}

json instances_to_json(const InstanceSet& set) {
  json instances = json::array();
  for (const Instance& inst : set.instances) instances.push_back(instance_to_json(inst));
  json generator = {{"seed", set.generator.seed}, {"objects", set.generator.objects}, {"count", set.generator.count}};
  if (const auto& d = set.generator.draws)
    generator["draws"] = {{"total", d->total},         {"accepted", d->accepted},   {"infeasible", d->infeasible},
                          {"trivial", d->trivial},     {"no_target", d->no_target}, {"unplaced", d->unplaced},
                          {"infeasible_fraction", d->fraction(d->infeasible)},
                          {"trivial_fraction", d->fraction(d->trivial)}};
  return json{{"format", kInstancesFormat},
              {"scene", scene_to_json(set.scene)},
              {"generator", generator},
              {"instances", instances}};
}

InstanceSet instances_from_json(const JsonCursor& c) {
  const std::string format = c.at("format").string();
  if (format != kInstancesFormat)
    c.at("format").fail("expected \"" + std::string(kInstancesFormat) + "\", found \"" + format + "\"");
  InstanceSet set;
  set.scene = scene_from_json(c.at("scene"));
  const JsonCursor gen = c.at("generator");
  set.generator.seed = gen.at("seed").unsigned_integer();
  set.generator.objects = static_cast<int>(gen.at("objects").integer(0, kMaxObjects));
  set.generator.count = static_cast<int>(gen.at("count").integer(0, 100000000));
  if (gen.has("draws")) {
    const JsonCursor d = gen.at("draws");
    constexpr std::int64_t kMaxDraws = std::int64_t{1} << 52;
    DrawCounts draws{d.at("total").integer(0, kMaxDraws),     d.at("accepted").integer(0, kMaxDraws),
                     d.at("infeasible").integer(0, kMaxDraws), d.at("trivial").integer(0, kMaxDraws),
                     d.at("no_target").integer(0, kMaxDraws),  d.at("unplaced").integer(0, kMaxDraws)};
    if (draws.accepted + draws.infeasible + draws.trivial + draws.no_target + draws.unplaced != draws.total)
      d.at("total").fail("is not the sum of accepted, infeasible, trivial, no_target and unplaced");
    for (const char* key : {"infeasible_fraction", "trivial_fraction"}) {
      const double found = d.at(key).number();
      const double expected = draws.fraction(std::string(key) == "trivial_fraction" ? draws.trivial : draws.infeasible);
      if (found != expected) d.at(key).fail("disagrees with the counts (expected " + json(expected).dump() + ")");
    }
    set.generator.draws = draws;
  }
  const JsonCursor list = c.at("instances");
  const std::size_t count = list.array_size();
  if (count == 0) list.fail("expected at least one instance");
  if (static_cast<std::size_t>(set.generator.count) != count)
    gen.at("count").fail("says " + std::to_string(set.generator.count) + " instances, the file has " + std::to_string(count));
  for (std::size_t i = 0; i < count; ++i) {
    Instance inst = instance_from_json(list.at(i), set.scene);
    if (set.generator.objects != 0 && inst.object_count() != set.generator.objects)
      list.at(i).at("objects").fail("has " + std::to_string(inst.object_count()) + " objects, the generator says " +
                                     std::to_string(set.generator.objects) + " (0 there allows any)");
    for (const Instance& other : set.instances)
      if (other.id == inst.id) list.at(i).at("id").fail("duplicate instance id \"" + inst.id + "\"");
    set.instances.push_back(std::move(inst));
  }
  return set;
}

InstanceSet load_instances(const std::string& path) {
  const json doc = read_json_file(path, FileKind::instances);
  return instances_from_json(JsonCursor(doc, path));
}

Scene load_scene(const std::string& name_or_path) {
  if (auto preset = scene_preset(name_or_path)) return *preset;
  std::error_code ec;
  if (std::filesystem::is_directory(name_or_path, ec)) throw InputError(name_or_path, "", "is a folder, not a file");
  if (!std::filesystem::is_regular_file(name_or_path, ec)) {
    std::string known;
    for (const auto& n : scene_preset_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError(name_or_path, "", "unknown scene: neither a preset (" + known + ") nor a JSON file");
  }
  const json doc = read_json_file(name_or_path, FileKind::scene);
  const JsonCursor c(doc, name_or_path);
  if (c.has("format")) return instances_from_json(c).scene;
  return scene_from_json(c);
}

}  // namespace duet
