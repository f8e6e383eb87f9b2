// duet show: an instance, its T-graphs, plans and one method's allocation as SVG.
#include <cstdio>
#include <memory>

#include "core/json_io.hpp"
#include "core/file_rules.hpp"
#include "experiments/cli/command.hpp"
#include "experiments/show.hpp"
#include "planners/allocation/registry.hpp"

namespace duet {

CommandAction declare_show(CLI::App& c) {
  auto o = std::make_shared<ShowOptions>();
  c.add_option("--instances", o->instances_path, "instances file")->required();
  c.add_option("--instance", o->instance, "instance id or index (default: the first)");
  c.add_option("--method", o->method, "method whose allocation is drawn")->capture_default_str();
  c.add_option("--out", o->out, "SVG file to write")->required();
  return [o] {
    check_output("--out", o->out, OutputKind::file, {o->instances_path});
    if (!find_allocator(o->method))
      throw InputError("--method", "", "unknown method \"" + o->method + "\" (known: " + allocator_names() + ")");
    write_show_svg(*o);
    std::fprintf(stderr, "duet: wrote %s\n", o->out.c_str());
    return 0;
  };
}

}  // namespace duet
