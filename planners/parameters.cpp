#include "planners/parameters.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <system_error>

namespace duet {
namespace {

bool integral(double v) { return std::isfinite(v) && v == std::floor(v); }

// A value as it is written back in messages: integers without a fraction
// or an exponent ("4000000", not "4e+06"), reals in their shortest form.
std::string format_value(double v, ParameterType type) {
  if (type == ParameterType::boolean) return v != 0.0 ? "true" : "false";
  char buffer[64];
  const auto [end, ec] = type == ParameterType::integer
                             ? std::to_chars(buffer, buffer + sizeof buffer, static_cast<long long>(v))
                             : std::to_chars(buffer, buffer + sizeof buffer, v);
  return ec == std::errc() ? std::string(buffer, end) : std::string("?");
}

// "integer in [1, 100000000]", "boolean (true or false)".
std::string type_and_range(const ParameterSpec& s) {
  if (s.type == ParameterType::boolean) return "boolean (true or false)";
  return std::string(parameter_type_name(s.type)) + " in [" + format_value(s.min, s.type) + ", " +
         format_value(s.max, s.type) + "]";
}

[[noreturn]] void reject(const ParameterSpec& s, const std::string& text, const std::string& what) {
  throw std::invalid_argument("parameter " + s.name + ": \"" + text + "\" " + what + " (" + type_and_range(s) + ")");
}

}  // namespace

const char* parameter_type_name(ParameterType type) {
  switch (type) {
    case ParameterType::integer: return "integer";
    case ParameterType::real: return "real";
    case ParameterType::boolean: return "boolean";
  }
  return "?";
}

ParameterValues::ParameterValues(std::vector<ParameterSpec> specs) : specs_(std::move(specs)) {
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const ParameterSpec& s = specs_[i];
    auto bad = [&](const std::string& what) { throw std::logic_error("parameter spec \"" + s.name + "\": " + what); };
    if (s.name.empty()) bad("empty name");
    for (std::size_t j = 0; j < i; ++j)
      if (specs_[j].name == s.name) bad("declared twice");
    if (!std::isfinite(s.min) || !std::isfinite(s.max) || !std::isfinite(s.default_value) || s.min > s.max)
      bad("bad range or default");
    if (s.default_value < s.min || s.default_value > s.max) bad("default outside its range");
    if (s.type == ParameterType::integer &&
        (!integral(s.min) || !integral(s.max) || !integral(s.default_value) ||
         s.min < std::numeric_limits<int>::min() || s.max > std::numeric_limits<int>::max()))
      bad("integer with a non-integral or too large bound or default");
    if (s.type == ParameterType::boolean && (s.min != 0.0 || s.max != 1.0 || !integral(s.default_value)))
      bad("boolean must range over [0, 1] with default 0 or 1");
    values_.push_back(s.default_value);
  }
}

bool ParameterValues::declares(const std::string& name) const {
  for (const ParameterSpec& s : specs_)
    if (s.name == name) return true;
  return false;
}

void ParameterValues::set(const std::string& name, const std::string& text) {
  if (!declares(name)) {
    std::string keys;
    for (const ParameterSpec& s : specs_) keys += (keys.empty() ? "" : ", ") + s.name;
    throw std::invalid_argument("unknown parameter \"" + name + "\" (" +
                                (keys.empty() ? std::string("none are declared") : "declared: " + keys) + ")");
  }
  const std::size_t i = index(name);
  const ParameterSpec& s = specs_[i];
  const char* first = text.data();
  const char* last = text.data() + text.size();
  double parsed = 0.0;
  switch (s.type) {
    case ParameterType::boolean:
      if (text != "true" && text != "false") reject(s, text, "is not a boolean");
      parsed = text == "true" ? 1.0 : 0.0;
      break;
    case ParameterType::integer: {
      long long v = 0;
      const auto [end, ec] = std::from_chars(first, last, v);
      if (ec == std::errc::result_out_of_range) reject(s, text, "is out of range");
      if (text.empty() || ec != std::errc() || end != last) reject(s, text, "is not an integer");
      parsed = static_cast<double>(v);
      break;
    }
    case ParameterType::real: {
      const auto [end, ec] = std::from_chars(first, last, parsed);
      if (ec == std::errc::result_out_of_range) reject(s, text, "is out of range");
      if (text.empty() || ec != std::errc() || end != last) reject(s, text, "is not a number");
      if (!std::isfinite(parsed)) reject(s, text, "is not finite");
      break;
    }
  }
  if (parsed < s.min || parsed > s.max) reject(s, text, "is out of range");
  values_[i] = parsed;
}

std::size_t ParameterValues::index(const std::string& name) const {
  for (std::size_t i = 0; i < specs_.size(); ++i)
    if (specs_[i].name == name) return i;
  throw std::logic_error("parameter " + name + " is not declared");
}

double ParameterValues::value(const std::string& name, ParameterType type) const {
  const std::size_t i = index(name);
  if (specs_[i].type != type)
    throw std::logic_error("parameter " + name + " is " + parameter_type_name(specs_[i].type) + ", read as " +
                           parameter_type_name(type));
  return values_[i];
}

double ParameterValues::real(const std::string& name) const { return value(name, ParameterType::real); }

int ParameterValues::integer(const std::string& name) const {
  return static_cast<int>(value(name, ParameterType::integer));
}

bool ParameterValues::boolean(const std::string& name) const { return value(name, ParameterType::boolean) != 0.0; }

std::string ParameterValues::text(const std::string& name) const {
  const std::size_t i = index(name);
  return format_value(values_[i], specs_[i].type);
}

nlohmann::json ParameterValues::to_json() const {
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    const ParameterSpec& s = specs_[i];
    switch (s.type) {
      case ParameterType::integer: out[s.name] = static_cast<long long>(values_[i]); break;
      case ParameterType::real: out[s.name] = values_[i]; break;
      case ParameterType::boolean: out[s.name] = values_[i] != 0.0; break;
    }
  }
  return out;
}

nlohmann::json ParameterValues::specs_to_json() const {
  nlohmann::json out = nlohmann::json::array();
  for (const ParameterSpec& s : specs_) {
    nlohmann::json entry{{"name", s.name}, {"type", parameter_type_name(s.type)}, {"description", s.description}};
    const ParameterValues one({s});
    entry["default"] = one.to_json()[s.name];
    if (s.type != ParameterType::boolean) {
      entry["min"] = s.type == ParameterType::integer ? nlohmann::json(static_cast<long long>(s.min)) : nlohmann::json(s.min);
      entry["max"] = s.type == ParameterType::integer ? nlohmann::json(static_cast<long long>(s.max)) : nlohmann::json(s.max);
    }
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace duet
