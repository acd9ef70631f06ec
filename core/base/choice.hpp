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
#include <type_traits>
#include <string>
#include <string_view>
#include <utility>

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
concept Choice = std::is_enum_v<E> && requires(E e) { ChoiceNames(e); };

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

}  // namespace roughscan::core
