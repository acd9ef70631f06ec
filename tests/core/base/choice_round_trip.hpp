// Checks one choice enum's name table (core/base/choice.hpp): every entry round-trips
// through its spelling (parse(name(v)) == v and name(parse(s)) == s), spellings and values
// are unique, and the '|'-list holds the spellings in table order.
#pragma once

#include <set>
#include <string>

#include <gtest/gtest.h>

#include "core/base/choice.hpp"

namespace roughscan::testing {

template <core::Choice E>
void ExpectChoiceTableRoundTrips() {
  std::set<std::string> names;
  std::set<E> values;
  std::string list;
  for (const auto& entry : ChoiceNames(E{})) {
    const std::string name(entry.name);
    EXPECT_FALSE(name.empty());
    EXPECT_EQ(name.find('|'), std::string::npos) << name;
    EXPECT_TRUE(names.insert(name).second) << "spelled twice: " << name;
    EXPECT_TRUE(values.insert(entry.value).second) << "value listed twice: " << name;
    const auto parsed = core::ParseChoice<E>(core::ChoiceName(entry.value));
    ASSERT_TRUE(parsed.has_value()) << name;
    EXPECT_EQ(*parsed, entry.value) << name;
    EXPECT_EQ(core::ChoiceName(*core::ParseChoice<E>(name)), name);
    list += (list.empty() ? "" : "|") + name;
  }
  EXPECT_EQ(core::ChoiceList<E>(), list);
  EXPECT_FALSE(core::ParseChoice<E>("no-such-choice").has_value());
}

}  // namespace roughscan::testing
