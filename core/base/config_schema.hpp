// Scenario schema by visitation: every config struct lists its keys once, with unit,
// range and documentation, in a `VisitFields(V& v)` template. The same listing drives the
// YAML loader and `--set` (app/), the generated schema in docs/scenarios.md, and defaults.
//
//   struct LaserConfig {
//     double power_mw{1.0};  // @pre > 0
//     template <class V> void VisitFields(V& v) {
//       v.Field("power_mw", power_mw, {.doc = "optical power", .unit = "mW", .min = 0,
//                                      .min_exclusive = true, .max = 10000});
//     }
//   };
//
// A visitor V provides:
//   v.Field(key, T& value, const FieldSpec&)   T: double, int, std::int64_t, std::uint64_t,
//                                               bool, std::string, std::vector<double>,
//                                               std::vector<std::string>, std::array<double, N>,
//                                               or any core::Choice enum (core/base/choice.hpp:
//                                               parsed, printed and listed through its table)
//   v.Section(key, S& sub, doc)                S has VisitFields
//   v.List(key, std::vector<S>& items, doc)    S has VisitFields (a YAML sequence of maps)
// Cross-field rules that a range cannot say go in the struct's Validate(), which throws
// ConfigError naming the dotted key.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace roughscan::core {

// Whether a field's type is the fixed-size list std::array<double, N> (visitors that write or
// describe fields tell it from a scalar with this).
template <class T>
struct IsDoubleArray : std::false_type {};
template <std::size_t N>
struct IsDoubleArray<std::array<double, N>> : std::true_type {};

// The documented contract of one key. Ranges apply to numbers (and to each element of a
// numeric list); `choices` is a '|'-separated list of allowed strings (empty: any string),
// for a string field that is not a closed set (`backend`: sim|hw|replay:*); a closed set is a
// choice enum, whose allowed values come from its name table instead.
struct FieldSpec {
  std::string_view doc;
  std::string_view unit = "";
  // Declared in the order the designated initializers use them: .min, .min_exclusive,
  // .max, .max_exclusive.
  double min = -std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  double max = std::numeric_limits<double>::infinity();
  bool max_exclusive = false;
  std::string_view choices = "";
  // For lists: allowed number of elements.
  std::size_t min_items = 0;
  std::size_t max_items = std::numeric_limits<std::size_t>::max();
  // A file path: the scenario loader resolves a relative one against the scenario file's
  // folder and requires the file to exist when the value is not empty.
  bool is_path = false;
};

// A bad value in a configuration: `key` is the dotted path ("sensor.laser.power_mw").
// The loader adds file, line and column when it knows them.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, const std::string& message)
      : std::runtime_error("key '" + key + "' " + message), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// Checks a number against a spec; returns an empty string when it is allowed, otherwise
// the reason ("must be > 0, got -1").
std::string CheckRange(double value, const FieldSpec& spec);

// Checks a string against spec.choices; empty string when allowed.
std::string CheckChoice(std::string_view value, const FieldSpec& spec);

}  // namespace roughscan::core
