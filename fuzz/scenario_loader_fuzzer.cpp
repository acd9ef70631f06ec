// libFuzzer target: the scenario loader (app/scenario_loader.hpp) on arbitrary YAML text.
// Lines "#set KEY=VALUE" at the top (YAML comments, so the rest still parses) become
// `--set` overrides. Bad input must end in app::InputError (one line naming where); any
// other exception, a crash, a sanitizer report or a loaded scenario holding a NaN/inf
// number is a finding.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "app/scenario_loader.hpp"
#include "app/verbs.hpp"
#include "fuzz/fuzz_support.hpp"

namespace {

using roughscan::app::InputError;
using roughscan::app::ScenarioOverride;

// Walks a loaded scenario through VisitFields and fails on any non-finite number: the
// loader must refuse NaN and inf for every key (they would reach the report).
class FiniteChecker {
 public:
  explicit FiniteChecker(std::string prefix) : prefix_(std::move(prefix)) {}

  template <class T>
  void Field(std::string_view key, T& value, const roughscan::core::FieldSpec& /*spec*/) {
    if constexpr (std::is_floating_point_v<T>) {
      Check(key, value);
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (double v : value) Check(key, v);
    } else if constexpr (requires { std::tuple_size<T>::value; }) {
      for (double v : value) Check(key, v);
    }
  }
  template <class S>
  void Section(std::string_view key, S& sub, std::string_view /*doc*/) {
    FiniteChecker inner(Dotted(key));
    sub.VisitFields(inner);
  }
  template <class S>
  void List(std::string_view key, std::vector<S>& items, std::string_view /*doc*/) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      FiniteChecker inner(Dotted(key) + "." + std::to_string(i));
      items[i].VisitFields(inner);
    }
  }

 private:
  std::string Dotted(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
  }
  void Check(std::string_view key, double v) const {
    if (!std::isfinite(v))
      roughscan::fuzz::Fail("loaded scenario key '" + Dotted(key) + "' is not finite");
  }
  std::string prefix_;
};

// The leading "#set KEY=VALUE" lines of the input.
std::vector<std::string> SetLines(std::string_view text) {
  std::vector<std::string> sets;
  constexpr std::string_view kTag = "#set ";
  while (text.substr(0, kTag.size()) == kTag) {
    const std::size_t eol = text.find('\n');
    sets.emplace_back(text.substr(
        kTag.size(), eol == std::string_view::npos ? std::string_view::npos : eol - kTag.size()));
    if (eol == std::string_view::npos) break;
    text.remove_prefix(eol + 1);
  }
  return sets;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(roughscan::fuzz::AsText(data, size));
  // A folder that does not exist anchors relative paths, so is_path keys resolve nowhere.
  const std::filesystem::path file = "/nonexistent/roughscan_fuzz/scenario.yaml";
  std::vector<ScenarioOverride> overrides;
  try {
    for (const auto& s : SetLines(text)) {
      overrides.push_back(roughscan::app::ParseSetArgument(s));
      // Each override alone against the schema (the sweep engine's check).
      try {
        roughscan::app::CheckOverride(overrides.back());
      } catch (const InputError&) {
      }
    }
    roughscan::app::Scenario scenario = roughscan::app::LoadScenarioFromText(text, file, overrides);
    FiniteChecker checker("");
    scenario.VisitFields(checker);
  } catch (const InputError& e) {
    // One line: a message with a newline would break the CLI contract (docs/design.md §7).
    const std::string_view what = e.what();
    if (what.empty()) roughscan::fuzz::Fail("InputError with an empty message");
  }
  return 0;
}
