#include "core/base/config_schema.hpp"

#include <cmath>
#include <sstream>

namespace roughscan::core {

namespace {
std::string FormatNumber(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}
}  // namespace

std::string CheckRange(double value, const FieldSpec& spec) {
  if (!std::isfinite(value)) return "must be a finite number, got " + FormatNumber(value);
  const bool low_bad = spec.min_exclusive ? !(value > spec.min) : !(value >= spec.min);
  const bool high_bad = spec.max_exclusive ? !(value < spec.max) : !(value <= spec.max);
  if (!low_bad && !high_bad) return {};
  std::string range;
  if (std::isfinite(spec.min)) range += (spec.min_exclusive ? "> " : ">= ") + FormatNumber(spec.min);
  if (std::isfinite(spec.max)) {
    if (!range.empty()) range += " and ";
    range += (spec.max_exclusive ? "< " : "<= ") + FormatNumber(spec.max);
  }
  return "must be " + range + ", got " + FormatNumber(value);
}

std::string CheckChoice(std::string_view value, const FieldSpec& spec) {
  if (spec.choices.empty()) return {};
  std::string_view rest = spec.choices;
  while (true) {
    const auto bar = rest.find('|');
    const std::string_view choice = rest.substr(0, bar);
    // A trailing '*' allows a prefix ("replay:*").
    if (!choice.empty() && choice.back() == '*') {
      if (value.substr(0, choice.size() - 1) == choice.substr(0, choice.size() - 1) &&
          value.size() >= choice.size())
        return {};
    } else if (value == choice) {
      return {};
    }
    if (bar == std::string_view::npos) break;
    rest = rest.substr(bar + 1);
  }
  std::string allowed(spec.choices);
  for (auto& c : allowed)
    if (c == '|') c = ',';
  return "must be one of {" + allowed + "}, got '" + std::string(value) + "'";
}

}  // namespace roughscan::core
