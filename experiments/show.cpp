#include "experiments/show.hpp"

#include <cstdarg>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/json_io.hpp"
#include "core/tgraph.hpp"
#include "planners/allocation/registry.hpp"
#include "planners/pipeline/pipeline.hpp"

namespace duet {
namespace {

// Robot colours of the paper's figures: r1 red, r2 blue.
const char* robot_colour(int robot) {
  static const char* colours[] = {"#d62728", "#1f5fbf", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
  return colours[(robot - 1) % 8];
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

__attribute__((format(printf, 1, 2))) std::string fmt(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

// One drawing of the shelf floor (world x right, y into the shelf) in a panel.
class Panel {
 public:
  Panel(const Scene& scene, double left, double top) : scene_(scene), left_(left), top_(top) {
    xmin_ = -scene.shelf.width / 2 - 0.12;
    ymax_ = scene.shelf.depth + 0.06;
  }
  static constexpr double kScale = 520.0;  // px per metre
  double width() const { return (scene_.shelf.width + 0.24) * kScale; }
  double height() const { return (scene_.shelf.depth + 0.06 + 0.36) * kScale; }
  double px(double x) const { return left_ + (x - xmin_) * kScale; }
  double py(double y) const { return top_ + 30 + (ymax_ - y) * kScale; }
  double len(double d) const { return d * kScale; }

 private:
  const Scene& scene_;
  double left_, top_, xmin_, ymax_;
};

void draw_shelf(std::ostringstream& svg, const Scene& scene, const Panel& p, const std::string& title) {
  const double half = scene.shelf.width / 2, depth = scene.shelf.depth, wall = scene.shelf.wall;
  svg << fmt("<text x='%.1f' y='%.1f' class='title'>", p.px(-half - 0.1), p.py(depth + 0.06) - 12) << escape(title)
      << "</text>\n";
  svg << fmt("<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' class='floor'/>\n", p.px(-half), p.py(depth),
             p.len(2 * half), p.len(depth));
  // Walls: left, right, back; the front (y = 0) is open.
  svg << fmt("<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' class='wall'/>\n", p.px(-half - wall), p.py(depth + wall),
             p.len(wall), p.len(depth + wall));
  svg << fmt("<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' class='wall'/>\n", p.px(half), p.py(depth + wall),
             p.len(wall), p.len(depth + wall));
  svg << fmt("<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' class='wall'/>\n", p.px(-half), p.py(depth + wall),
             p.len(2 * half), p.len(wall));
  svg << fmt("<text x='%.1f' y='%.1f' class='note'>open front</text>\n", p.px(-half), p.py(0) + 14);
  for (const RobotSetup& r : scene.robots) {
    svg << fmt("<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='%s' opacity='0.25'/>\n", p.px(r.base.x) - 14,
               p.py(r.base.y) - 14, 28.0, 28.0, robot_colour(r.id));
    svg << fmt("<circle cx='%.1f' cy='%.1f' r='7' fill='%s'/>\n", p.px(r.node.x), p.py(r.node.y), robot_colour(r.id));
    svg << fmt("<text x='%.1f' y='%.1f' class='robot' fill='%s'>R%d</text>\n", p.px(r.node.x) + 10, p.py(r.node.y) + 5,
               robot_colour(r.id), r.id);
  }
}

void draw_objects(std::ostringstream& svg, const Instance& inst, const Panel& p, const std::vector<int>& owner,
                  const std::vector<int>& order) {
  for (const Object& o : inst.objects) {
    const bool target = o.id == inst.target;
    const int who = owner[static_cast<std::size_t>(o.id)];
    const std::string fill = who > 0 ? robot_colour(who) : (target ? "#ffd92f" : "#d9d9d9");
    svg << fmt("<circle cx='%.1f' cy='%.1f' r='%.1f' fill='%s' fill-opacity='%s' stroke='%s' stroke-width='%s'/>\n",
               p.px(o.x), p.py(o.y), p.len(o.r), fill.c_str(), who > 0 ? "0.55" : "1", target ? "#000" : "#555",
               target ? "3" : "1");
    svg << fmt("<text x='%.1f' y='%.1f' class='oid'>%d</text>\n", p.px(o.x), p.py(o.y) + 4, o.id);
    if (target)
      svg << fmt("<text x='%.1f' y='%.1f' class='target'>target</text>\n", p.px(o.x), p.py(o.y) + p.len(o.r) + 12);
    if (order[static_cast<std::size_t>(o.id)] > 0)
      svg << fmt("<text x='%.1f' y='%.1f' class='order' fill='%s'>#%d</text>\n", p.px(o.x) + p.len(o.r) + 2,
                 p.py(o.y) - p.len(o.r), robot_colour(who), order[static_cast<std::size_t>(o.id)]);
  }
}

std::string plan_text(const std::optional<Plan>& plan, int target) {
  if (!plan) return "no plan";
  std::string s = "(";
  for (std::size_t i = 0; i < plan->objects.size(); ++i) {
    if (i) s += ", ";
    s += plan->objects[i] == target ? "t=" + std::to_string(target) : std::to_string(plan->objects[i]);
  }
  return s + ")";
}

}  // namespace

std::string render_show_svg(const Scene& scene, const Instance& inst, const RunRecord& run) {
  const Clutter clutter(inst, scene);
  const int robots = scene.robot_count();
  const Panel probe(scene, 0, 0);
  const double pw = probe.width() + 20, ph = probe.height() + 40;
  const int columns = robots >= 2 ? 2 : 1;
  const int graph_rows = (robots + columns - 1) / columns;
  const double steps_top = ph * (graph_rows + 1);
  const double cell_w = 74, cell_h = 26;
  const double width = std::max(pw * columns, 120 + cell_w * static_cast<double>(run.schedule.steps.size())) + 20;
  const double height = steps_top + 60 + cell_h * robots + 30;
  std::ostringstream svg;
  svg << fmt("<svg xmlns='http://www.w3.org/2000/svg' width='%.0f' height='%.0f' viewBox='0 0 %.0f %.0f' "
             "font-family='DejaVu Sans, Arial, sans-serif'>\n", width, height, width, height);
  svg << "<style>.title{font-size:15px;font-weight:bold}.note{font-size:11px;fill:#666}.target{font-size:11px;font-weight:bold;text-anchor:middle}.oid{font-size:10px;"
         "text-anchor:middle}.order{font-size:12px;font-weight:bold}.robot{font-size:13px;font-weight:bold}"
         ".floor{fill:#fbf7ef;stroke:none}.wall{fill:#8c7b6b}.cell{font-size:10px;text-anchor:middle}</style>\n";
  svg << "<rect width='100%' height='100%' fill='white'/>\n";
  const std::vector<int> none(static_cast<std::size_t>(inst.object_count()), 0);

  // One panel per robot: its T-graph in the initial state and its plan O_R^i.
  for (int r = 1; r <= robots; ++r) {
    const Panel p(scene, 10 + pw * ((r - 1) % columns), ph * ((r - 1) / columns));
    const TGraph graph(clutter, r, ObjectSet{}, ObjectSet{});
    const auto plan = graph.plan(inst.target);
    draw_shelf(svg, scene, p, "Robot " + std::to_string(r) + ": T-graph, plan O_R^" + std::to_string(r) + " = " +
                                  plan_text(plan, inst.target));
    // An edge is drawn when it is free in either direction (the hand rule's
    // edges are directed; the disc rule's are symmetric).
    const auto& nodes = graph.nodes();
    for (std::size_t u = 0; u < nodes.size(); ++u)
      for (std::size_t v = u + 1; v < nodes.size(); ++v)
        if (graph.adjacent(static_cast<int>(u), static_cast<int>(v)) ||
            graph.adjacent(static_cast<int>(v), static_cast<int>(u)))
          svg << fmt("<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='%s' stroke-opacity='0.22' stroke-width='1'/>\n",
                     p.px(nodes[u].position.x), p.py(nodes[u].position.y), p.px(nodes[v].position.x),
                     p.py(nodes[v].position.y), robot_colour(r));
    if (plan) {
      Vec2 from = clutter.robot_node(r);
      for (int o : plan->objects) {
        const Vec2 to = clutter.centre(o);
        svg << fmt("<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='%s' stroke-width='5' stroke-opacity='0.8'/>\n",
                   p.px(from.x), p.py(from.y), p.px(to.x), p.py(to.y), robot_colour(r));
        from = to;
      }
    }
    draw_objects(svg, inst, p, none, none);
  }

  // The allocation: relocated objects filled with their robot's colour, in order.
  {
    const Panel p(scene, 10, ph * graph_rows);
    std::vector<int> owner = none, order = none;
    std::string xr;
    for (std::size_t j = 0; j < run.sequence.size(); ++j) {
      owner[static_cast<std::size_t>(run.sequence[j].object)] = run.sequence[j].robot;
      order[static_cast<std::size_t>(run.sequence[j].object)] = static_cast<int>(j) + 1;
      xr += (j ? ", r" : "r") + std::to_string(run.sequence[j].robot);
    }
    const AllocatorInfo* info = find_allocator(run.method);
    std::string title = (info ? info->label : run.method) + ": X_R = (" + xr + "), " + std::to_string(run.switches()) +
                        " switches";
    if (run.switching_rate()) title += fmt(" (rate %.0f%%)", 100.0 * *run.switching_rate());
    if (!run.success) title += ", failed: " + failure_text(run.failure);
    draw_shelf(svg, scene, p, title);
    draw_objects(svg, inst, p, owner, order);

  }

  // The MMAS steps: one row per robot, one column per step (paper Fig. 3).
  svg << fmt("<text x='10' y='%.1f' class='title'>Action sequence (MMAS): %zu steps</text>\n", steps_top + 20,
             run.schedule.steps.size());
  svg << fmt("<text x='330' y='%.1f' class='note'>instance %s, N = %d; #k = order of relocation; task level</text>\n",
             steps_top + 20, escape(inst.id).c_str(), inst.object_count());
  for (int r = 1; r <= robots; ++r)
    svg << fmt("<text x='14' y='%.1f' class='robot' fill='%s'>robot %d</text>\n", steps_top + 50 + cell_h * (r - 1) + 17,
               robot_colour(r), r);
  for (std::size_t s = 0; s < run.schedule.steps.size(); ++s) {
    const double x = 100 + cell_w * static_cast<double>(s);
    svg << fmt("<text x='%.1f' y='%.1f' class='cell'>%zu</text>\n", x + cell_w / 2, steps_top + 44, s + 1);
    for (const Action& a : run.schedule.steps[s]) {
      const double y = steps_top + 50 + cell_h * (a.robot - 1);
      const bool carrying = a.kind == ActionKind::standby_carrying;
      std::string label = std::string(action_name(a.kind));
      if (a.kind != ActionKind::standby_empty) label += " o" + std::to_string(a.object);
      svg << fmt("<rect x='%.1f' y='%.1f' width='%.1f' height='%.1f' fill='%s' fill-opacity='%s' stroke='white'/>\n", x, y,
                 cell_w, cell_h, robot_colour(a.robot), a.kind == ActionKind::pick || a.kind == ActionKind::place ? "0.75" : (carrying ? "0.45" : "0.2"));
      svg << fmt("<text x='%.1f' y='%.1f' class='cell'>", x + cell_w / 2, y + 17) << label << "</text>\n";
    }
  }
  svg << "</svg>\n";
  return svg.str();
}

void write_show_svg(const ShowOptions& options) {
  const InstanceSet set = load_instances(options.instances_path);
  const Instance* chosen = nullptr;
  if (options.instance.empty()) {
    chosen = &set.instances.front();
  } else {
    for (const Instance& inst : set.instances)
      if (inst.id == options.instance) chosen = &inst;
    if (!chosen && options.instance.find_first_not_of("0123456789") == std::string::npos &&
        options.instance.size() < 9) {
      const auto index = std::stoul(options.instance);
      if (index < set.instances.size()) chosen = &set.instances[index];
    }
    if (!chosen)
      throw InputError(options.instances_path, "/instances",
                       "no instance with id or index \"" + options.instance + "\" (" +
                           std::to_string(set.instances.size()) + " instances)");
  }
  const RunRecord run = run_pipeline(set.scene, *chosen, options.method);
  write_file_atomic(options.out, render_show_svg(set.scene, *chosen, run));
}

}  // namespace duet
