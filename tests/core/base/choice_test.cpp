#include "core/base/choice.hpp"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "core/base/surface_class.hpp"
#include "tests/core/base/choice_round_trip.hpp"

namespace roughscan::core {
namespace {

// A choice enum of the test's own, with a value the table leaves out (a bug to print).
enum class Fruit { kApple, kPear, kQuince, kOutside };
constexpr ChoiceTable<Fruit, 3> kFruitNames{
    {{Fruit::kApple, "apple"}, {Fruit::kPear, "pear"}, {Fruit::kQuince, "quince"}}};
constexpr const auto& ChoiceNames(Fruit) { return kFruitNames; }

static_assert(Choice<Fruit>);
static_assert(!Choice<int>);
static_assert(ParseChoice<Fruit>("pear") == Fruit::kPear);  // usable at compile time
static_assert(ChoiceName(Fruit::kQuince) == "quince");

TEST(ChoiceTest, ParsesPrintsAndListsThroughTheTable) {
  testing::ExpectChoiceTableRoundTrips<Fruit>();
  EXPECT_EQ(ChoiceList<Fruit>(), "apple|pear|quince");
  EXPECT_EQ(ChoiceSpellings<Fruit>(), (std::vector<std::string>{"apple", "pear", "quince"}));
  EXPECT_EQ(ChoiceName(Fruit::kOutside), "?");
  // Spellings are exact: no case folding, no trimming.
  EXPECT_FALSE(ParseChoice<Fruit>("Pear"));
  EXPECT_FALSE(ParseChoice<Fruit>(" pear"));
}

TEST(ChoiceTest, RefusalNamesTheValueAndEveryAllowedSpelling) {
  EXPECT_EQ(ChoiceError<Fruit>("plum"), "must be one of {apple,pear,quince}, got 'plum'");
  EXPECT_EQ(ParseChoiceOrThrow<Fruit>("apple", "fruit"), Fruit::kApple);
  try {
    ParseChoiceOrThrow<Fruit>("plum", "fruit");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "fruit must be one of {apple,pear,quince}, got 'plum'");
  }
}

TEST(ChoiceTest, SurfaceClassTableRoundTrips) {
  testing::ExpectChoiceTableRoundTrips<SurfaceClass>();
  EXPECT_EQ(ChoiceList<SurfaceClass>(),
            "unknown|smooth|dirt|grass|mulch|gravel|coarse_gravel|rough_paper");
  // The wrappers the reports use agree with the table; a stray byte reads as unknown.
  for (const auto& entry : kSurfaceClassNames) {
    EXPECT_EQ(SurfaceClassName(entry.value), entry.name);
    EXPECT_EQ(ParseSurfaceClass(entry.name), entry.value);
  }
  EXPECT_EQ(SurfaceClassName(static_cast<SurfaceClass>(200)), "unknown");
}

}  // namespace
}  // namespace roughscan::core
