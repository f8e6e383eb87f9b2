// Lookups in a registry of named entries (the allocation methods, the
// motion planners): each entry has a `name`, the registry's order is the
// order of the names.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "planners/parameters.hpp"

namespace duet {

/// What every entry of a registry says of itself; registries add their
/// factory and their own facts.
struct NamedEntry {
  std::string name;         // as on the command line: "search", "rrtconnect"
  std::string label;        // as in tables: "SEARCH", "RRTConnect"
  std::string description;
  std::vector<ParameterSpec> parameters;  // declared parameters, for --param and the results header
};

/// The entry called `name`, or nullptr.
template <typename Info>
const Info* find_named(const std::vector<Info>& registry, std::string_view name) {
  for (const Info& info : registry)
    if (info.name == name) return &info;
  return nullptr;
}

/// "a, b, c": for error messages.
template <typename Info>
std::string joined_names(const std::vector<Info>& registry) {
  std::string names;
  for (const Info& info : registry) names += (names.empty() ? "" : ", ") + info.name;
  return names;
}

}  // namespace duet
