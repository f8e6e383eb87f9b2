// A read position in a parsed JSON document (DESIGN §2, §12): typed
// accessors that report the first problem as an InputError naming the file,
// the JSON pointer and what is wrong; the command-line tool prints it as one
// line and exits with status 2.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace duet {

class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string pointer, std::string message);
  const std::string& file() const { return file_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& message() const { return message_; }

 private:
  std::string file_, pointer_, message_;
};

/// A read position in a parsed document: typed accessors that throw
/// InputError with this position's JSON pointer.
class JsonCursor {
 public:
  JsonCursor(const nlohmann::json& value, std::string file, std::string pointer = "");

  const nlohmann::json& value() const { return *value_; }
  const std::string& pointer() const { return pointer_; }
  const std::string& file() const { return file_; }
  [[noreturn]] void fail(const std::string& message) const;

  bool has(const std::string& key) const;
  JsonCursor at(const std::string& key) const;  // requires an object with that key
  JsonCursor at(std::size_t index) const;
  std::size_t array_size() const;               // requires an array

  double number() const;  // finite
  double positive() const;
  double non_negative() const;
  std::int64_t integer(std::int64_t lo, std::int64_t hi) const;
  std::uint64_t unsigned_integer() const;
  bool boolean() const;
  std::string string() const;

 private:
  const nlohmann::json* value_;
  std::string file_;
  std::string pointer_;
};

/// Numbers in error messages: a value from a file as written (its shortest
/// round trip), and a bound computed from such values, to 6 significant digits.
std::string written_number(double v);
std::string bound_number(double v);

}  // namespace duet
