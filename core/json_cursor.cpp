// A read position in a parsed JSON document and the error it reports (core/json_cursor.hpp).
#include "core/json_cursor.hpp"

#include <cstdio>

namespace duet {

using nlohmann::json;

InputError::InputError(std::string file, std::string pointer, std::string message)
    : std::runtime_error(file + ": " + (pointer.empty() ? std::string("(document)") : pointer) +
                         ": " + message),
      file_(std::move(file)),
      pointer_(std::move(pointer)),
      message_(std::move(message)) {}

JsonCursor::JsonCursor(const json& value, std::string file, std::string pointer)
    : value_(&value), file_(std::move(file)), pointer_(std::move(pointer)) {}

void JsonCursor::fail(const std::string& message) const {
  throw InputError(file_, pointer_, message);
}

namespace {
std::string type_name(const json& v) { return v.type_name(); }
// RFC 6901 escaping of a key inside a pointer.
std::string escape(const std::string& key) {
  std::string out;
  for (char ch : key) {
    if (ch == '~') out += "~0";
    else if (ch == '/') out += "~1";
    else out += ch;
  }
  return out;
}
}  // namespace

bool JsonCursor::has(const std::string& key) const {
  return value_->is_object() && value_->contains(key);
}

JsonCursor JsonCursor::at(const std::string& key) const {
  if (!value_->is_object()) fail("expected an object, found " + type_name(*value_));
  auto it = value_->find(key);
  if (it == value_->end()) fail("missing key \"" + key + "\"");
  return JsonCursor(*it, file_, pointer_ + "/" + escape(key));
}

JsonCursor JsonCursor::at(std::size_t index) const {
  return JsonCursor((*value_)[index], file_, pointer_ + "/" + std::to_string(index));
}

std::size_t JsonCursor::array_size() const {
  if (!value_->is_array()) fail("expected an array, found " + type_name(*value_));
  return value_->size();
}

double JsonCursor::number() const {
  if (!value_->is_number()) fail("expected a number, found " + type_name(*value_));
  const double v = value_->get<double>();
  if (!std::isfinite(v)) fail("expected a finite number");
  return v;
}

double JsonCursor::positive() const {
  const double v = number();
  if (!(v > 0.0)) fail("expected a positive number, found " + value_->dump());
  return v;
}

double JsonCursor::non_negative() const {
  const double v = number();
  if (v < 0.0) fail("expected a non-negative number, found " + value_->dump());
  return v;
}

std::int64_t JsonCursor::integer(std::int64_t lo, std::int64_t hi) const {
  if (!value_->is_number_integer())
    fail("expected an integer, found " + (value_->is_number() ? value_->dump() : type_name(*value_)));
  if (value_->is_number_unsigned() && value_->get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
    fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found " +
         value_->dump());
  const auto v = value_->get<std::int64_t>();
  if (v < lo || v > hi)
    fail("expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], found " +
         value_->dump());
  return v;
}

std::uint64_t JsonCursor::unsigned_integer() const {
  if (!value_->is_number_integer() || (!value_->is_number_unsigned() && value_->get<std::int64_t>() < 0))
    fail("expected a non-negative integer, found " + value_->dump());
  return value_->get<std::uint64_t>();
}

bool JsonCursor::boolean() const {
  if (!value_->is_boolean()) fail("expected true or false, found " + type_name(*value_));
  return value_->get<bool>();
}

std::string JsonCursor::string() const {
  if (!value_->is_string()) fail("expected a string, found " + type_name(*value_));
  return value_->get<std::string>();
}

std::string written_number(double v) { return json(v).dump(); }

std::string bound_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

}  // namespace duet
