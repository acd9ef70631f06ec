// Options that are choices are enums with one name table each (docs/design.md §7), as
// Ceres does in types.h: the table is the only place a choice's spelling is written.
// Parsing (scenario files, --set, CLI flags) and printing (reports, the schema page, error
// messages) go through it; code compares enum values, never strings.
//
//   enum class Detrend { kLeastSquares, kHuber };
//   constexpr ChoiceTable<Detrend, 2> kDetrendNames{{{Detrend::kLeastSquares, "ls"},
//                                                    {Detrend::kHuber, "huber"}}};
//   constexpr const auto& ChoiceNames(Detrend) { return kDetrendNames; }  // found by ADL
//
// With that one function, `ParseChoice<Detrend>("huber")`, `ChoiceName(Detrend::kHuber)`
// and `ChoiceList<Detrend>()` ("ls|huber", the schema's allowed values) work, and the
// config visitors accept a Detrend field like any other.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace roughscan::core {

template <class E>
struct ChoiceEntry {
  E value;
  std::string_view name;
};

template <class E, std::size_t N>
using ChoiceTable = std::array<ChoiceEntry<E>, N>;

// An enum with a name table: `ChoiceNames(E{})` is found by argument-dependent lookup.
template <class E>
concept Choice = std::is_enum_v<E> && requires(E e) {
  ChoiceNames(e);
};

// The value spelled `name`, or nothing when no entry has that spelling.
template <Choice E>
constexpr std::optional<E> ParseChoice(std::string_view name) {
  for (const auto& entry : ChoiceNames(E{}))
    if (entry.name == name) return entry.value;
  return std::nullopt;
}

// The spelling of `value` ("?" for a value outside the table, which is a bug).
template <Choice E>
constexpr std::string_view ChoiceName(E value) {
  for (const auto& entry : ChoiceNames(E{}))
    if (entry.value == value) return entry.name;
  return "?";
}

// Every spelling, '|'-separated, in table order: FieldSpec::choices and error messages.
template <Choice E>
std::string ChoiceList() {
  std::string out;
  for (const auto& entry : ChoiceNames(E{})) {
    if (!out.empty()) out += '|';
    out += entry.name;
  }
  return out;
}

// Every spelling, in table order (CLI validators, did-you-mean suggestions).
template <Choice E>
std::vector<std::string> ChoiceSpellings() {
  std::vector<std::string> names;
  for (const auto& entry : ChoiceNames(E{})) names.emplace_back(entry.name);
  return names;
}

// The reason a spelling is refused, in the scenario loader's words:
// "must be one of {ls,huber,tukey,theil-sen}, got 'median'".
template <Choice E>
std::string ChoiceError(std::string_view name) {
  std::string allowed = ChoiceList<E>();
  for (auto& c : allowed)
    if (c == '|') c = ',';
  return "must be one of {" + allowed + "}, got '" + std::string(name) + "'";
}

// The value spelled `name`, for callers outside the scenario loader (CLI flags, files):
// throws std::invalid_argument "<what> must be one of {...}, got '<name>'".
template <Choice E>
E ParseChoiceOrThrow(std::string_view name, std::string_view what) {
  if (const auto value = ParseChoice<E>(name)) return *value;
  throw std::invalid_argument(std::string(what) + " " + ChoiceError<E>(name));
}

}  // namespace roughscan::core
