// The allocation methods by name (DESIGN §6, §13): the command-line tool and
// the results header both read this table.  A new method is one new file in
// this folder defining make_<name>(), plus one line in registry.cpp (the
// build picks up every .cpp file here).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "planners/allocation/allocator.hpp"

namespace duet {

using AllocatorFactory = std::unique_ptr<Allocator> (*)(std::uint64_t run_seed);

struct AllocatorInfo {
  std::string name;         // as on the command line: "search"
  std::string label;        // as in the paper's tables: "SEARCH"
  bool offline = false;     // plans every task before execution (paper §IV-C)
  std::string description;
  AllocatorFactory create = nullptr;
};

/// Every registered method, in the paper's column order.
const std::vector<AllocatorInfo>& allocator_registry();
/// A method by name, or nullptr.
const AllocatorInfo* find_allocator(std::string_view name);
/// "search, greedy, distance, random": for error messages.
std::string allocator_names();

// The paper's factories, one per file (tests and benchmarks call them directly).
std::unique_ptr<Allocator> make_search(std::uint64_t run_seed);
std::unique_ptr<Allocator> make_greedy(std::uint64_t run_seed);
std::unique_ptr<Allocator> make_distance(std::uint64_t run_seed);
std::unique_ptr<Allocator> make_random(std::uint64_t run_seed);

}  // namespace duet
