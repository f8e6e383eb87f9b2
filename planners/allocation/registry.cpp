#include "planners/allocation/registry.hpp"

#include "planners/named_registry.hpp"

namespace duet {

// Every method, in the paper's column order, then the methods beyond the
// paper: identifier, name, label, offline, description.  A new method is one
// file in this folder defining <identifier>_parameters() and
// make_<identifier>(std::uint64_t, const ParameterValues&), plus one X(...)
// line here, which also declares both.
#define DUET_ALLOCATORS(X)                                                                                      \
  X(search, "search", "SEARCH", true, "uniform-cost search maximizing switches (paper §IV-B1)")                 \
  X(greedy, "greedy", "GREEDY", false, "online: switch robots whenever the other can access (paper §IV-B2)")    \
  X(distance, "distance", "DISTANCE", false, "online: the closer robot that can access (paper §V)")             \
  X(random, "random", "RANDOM", false, "online: a random robot that can access (paper §V)")                     \
  X(search_l, "search-l", "SEARCH-L", true, "SEARCH with plan length first: fewest objects, then most switches") \
  X(makespan, "makespan", "MAKESPAN", true, "A* on the MMAS makespan of a fitted duration model")

#define DUET_DECLARE_FACTORY(id, name, label, offline, description) \
  std::vector<ParameterSpec> id##_parameters();                      \
  std::unique_ptr<Allocator> make_##id(std::uint64_t run_seed, const ParameterValues& parameters);
DUET_ALLOCATORS(DUET_DECLARE_FACTORY)

const std::vector<AllocatorInfo>& allocator_registry() {
#define DUET_ENTRY(id, name, label, offline, description) {{name, label, description, id##_parameters()}, offline, make_##id},
  static const std::vector<AllocatorInfo> registry{DUET_ALLOCATORS(DUET_ENTRY)};
  return registry;
}

const AllocatorInfo* find_allocator(std::string_view name) { return find_named(allocator_registry(), name); }

std::string allocator_names() { return joined_names(allocator_registry()); }

std::vector<std::string> paper_methods() { return {"search", "greedy", "distance", "random"}; }

ParameterValues allocator_parameters(const AllocatorInfo& info) { return ParameterValues(info.parameters); }

}  // namespace duet
