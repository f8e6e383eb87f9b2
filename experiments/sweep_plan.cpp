#include "experiments/sweep_plan.hpp"

#include "core/json_io.hpp"

namespace duet {

Shard parse_shard(const std::string& text) {
  Shard shard;
  const std::size_t slash = text.find('/');
  const auto number = [&](const std::string& part, int& value) {
    if (part.empty() || part.size() > 6 || part.find_first_not_of("0123456789") != std::string::npos) return false;
    value = std::stoi(part);
    return true;
  };
  if (slash == std::string::npos || !number(text.substr(0, slash), shard.index) ||
      !number(text.substr(slash + 1), shard.count) || shard.count < 1 || shard.index >= shard.count)
    throw InputError("--shard", "", "expected i/n with 0 <= i < n, got \"" + text + "\"");
  return shard;
}

RunKey SweepPlan::key(std::size_t index) const { return {instances[instance_of(index)], methods[method_of(index)]}; }

int SweepPlan::shard_of(std::size_t index) const {
  return static_cast<int>(index % static_cast<std::size_t>(shard.count));
}

std::vector<std::size_t> SweepPlan::slice() const {
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < size(); ++i)
    if (shard_of(i) == shard.index) indices.push_back(i);
  return indices;
}

}  // namespace duet
