// The command line's own errors: a misspelt verb or option gets one line with the closest
// name and exit code 2 (app/verbs.cpp), from the edit distance of app/did_you_mean.hpp.
#include "app/did_you_mean.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/app/verb_process.hpp"

namespace roughscan::app {
namespace {

TEST(DidYouMeanTest, EditDistanceCountsSingleCharacterEdits) {
  EXPECT_EQ(EditDistance("", ""), 0u);
  EXPECT_EQ(EditDistance("run", "run"), 0u);
  EXPECT_EQ(EditDistance("runn", "run"), 1u);       // deletion
  EXPECT_EQ(EditDistance("rn", "run"), 1u);         // insertion
  EXPECT_EQ(EditDistance("gravle", "gravel"), 2u);  // a swap is two substitutions
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("abc", ""), 3u);
}

TEST(DidYouMeanTest, ClosestMatchIsNearOrAPrefix) {
  const std::vector<std::string> verbs{"run", "render", "record", "analyze", "templates"};
  EXPECT_EQ(ClosestMatch("runn", verbs), "run");
  EXPECT_EQ(ClosestMatch("rendr", verbs), "render");
  EXPECT_EQ(ClosestMatch("temp", verbs), "templates");  // a prefix of 3+ characters
  EXPECT_EQ(ClosestMatch("xyzzy", verbs), "");          // nothing is that close
  EXPECT_EQ(DidYouMean("analyse", verbs), "; did you mean 'analyze'?");
  EXPECT_EQ(DidYouMean("zz", verbs), "");
}

using test::VerbResult;

class CliTest : public test::VerbTest {
 protected:
  CliTest() : VerbTest("roughscan_cli_") {}
};

TEST_F(CliTest, MisspeltVerbNamesTheClosestVerb) {
  const VerbResult r = Run("runn scenarios/quickstart.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(
      r.err.rfind("roughscan: error: unknown verb 'runn'; did you mean 'run'? (verbs: run, ", 0),
      0u)
      << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  EXPECT_EQ(Run("xyzzy").err.find("did you mean"), std::string::npos);
}

TEST_F(CliTest, MisspeltOptionNamesTheClosestOptionOfItsVerb) {
  const VerbResult r = Run("run scenarios/quickstart.yaml --frame 10");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'--frame' is not an option here; did you mean '--frames'?"),
            std::string::npos)
      << r.err;
  const VerbResult a = Run("analyze p.csv --scales 0.1");
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("did you mean '--scales-m'?"), std::string::npos) << a.err;
}

}  // namespace
}  // namespace roughscan::app
