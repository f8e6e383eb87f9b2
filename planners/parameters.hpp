// Declared parameters (DESIGN §12, §13), in the manner of OMPL's
// ParamSet: a method or a planner declares its parameters by name, type,
// default and range, so that the command line can set them
// (`--param METHOD.KEY=VALUE`) and the results header can record the values
// in force.  Plain values: no OMPL.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace duet {

enum class ParameterType { integer, real, boolean };

/// One declared parameter.  Booleans hold 0 or 1; the range is inclusive.
struct ParameterSpec {
  std::string name;          // as on the command line: "node_limit"
  ParameterType type = ParameterType::real;
  double default_value = 0.0;
  double min = 0.0;
  double max = 0.0;
  std::string description;   // one line, for --help and the docs
};

/// The values in force for a list of declared parameters: the defaults
/// unless set.
class ParameterValues {
 public:
  ParameterValues() = default;
  /// std::logic_error if a spec is malformed: an empty or repeated name, an
  /// empty or non-finite range, a default outside it, a non-integral bound
  /// or default for an integer or boolean.
  explicit ParameterValues(std::vector<ParameterSpec> specs);

  /// Sets `name` from its text: an integer ("4000"), a real ("0.5", "1e-3")
  /// or "true"/"false", exactly (no spaces, no trailing characters, no nan or
  /// inf), inside the declared range.  std::invalid_argument with one line
  /// naming the key, what is wrong, the type and range (or, for an unknown
  /// key, the declared keys).
  void set(const std::string& name, const std::string& text);

  /// The value of a declared parameter; std::logic_error if `name` is not
  /// declared or is declared with another type (a programming error).
  double real(const std::string& name) const;
  int integer(const std::string& name) const;
  bool boolean(const std::string& name) const;

  /// The value as set() reads it back: "4000", "0.05", "true" (reals in
  /// their shortest exact form).  std::logic_error if `name` is not declared.
  std::string text(const std::string& name) const;

  const std::vector<ParameterSpec>& specs() const { return specs_; }
  /// Whether `name` is declared.
  bool declares(const std::string& name) const;

  /// {"key": value}: integers as JSON integers, booleans as booleans.
  nlohmann::json to_json() const;
  /// [{"name", "type", "default", "min", "max", "description"}], in declaration order.
  nlohmann::json specs_to_json() const;

 private:
  std::size_t index(const std::string& name) const;  // std::logic_error if undeclared
  double value(const std::string& name, ParameterType type) const;  // std::logic_error if undeclared or another type
  std::vector<ParameterSpec> specs_;
  std::vector<double> values_;  // values_[i] for specs_[i]
};

/// "integer", "real", "boolean".
const char* parameter_type_name(ParameterType type);

}  // namespace duet
