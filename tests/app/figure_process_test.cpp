// app::FigureProcess (app/runner.hpp): the figure script started before a run's frames
// draws only when told, after the run's files exist; a run that ends without telling it
// leaves no figures and no process behind. The drawing of a whole run is covered end to end
// by RunVerbTest.FiguresWhenMatplotlibIsThere.
#include "app/runner.hpp"

#include <sys/wait.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>

#include "tests/app/verb_process.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;

class FigureProcessTest : public test::VerbTest {
 protected:
  FigureProcessTest() : VerbTest("roughscan_figure_process_test_") {}
  void SetUp() override {
    if (std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "python3-matplotlib is not installed";
    VerbTest::SetUp();  // dir_: a scratch folder of this test's own
  }
  // True when this process has no child left to wait for.
  static bool NoChildLeft() { return waitpid(-1, nullptr, WNOHANG) < 0 && errno == ECHILD; }
};

TEST_F(FigureProcessTest, NotRequestedStartsNothing) {
  FigureProcess figures(dir_, false);
  EXPECT_TRUE(NoChildLeft());
  EXPECT_EQ(figures.Draw(), "not requested");
  EXPECT_FALSE(fs::exists(dir_ / "figures"));
}

TEST_F(FigureProcessTest, StartedLateItStartsOnlyWhenToldToDraw) {
  FigureProcess figures(dir_, true, /*early=*/false);
  EXPECT_TRUE(NoChildLeft());
  EXPECT_EQ(figures.Draw().rfind("failed", 0), 0u);  // no report.json here
  EXPECT_TRUE(NoChildLeft());
}

TEST_F(FigureProcessTest, ARunThatEndsWithoutTellingItLeavesNoFiguresAndNoProcess) {
  {
    FigureProcess figures(dir_, true);
    EXPECT_FALSE(NoChildLeft());  // started before the frames
  }
  EXPECT_TRUE(NoChildLeft());
  EXPECT_FALSE(fs::exists(dir_ / "figures"));
}

TEST_F(FigureProcessTest, ToldToDrawItReadsTheRunsFilesThenAndSaysWhenItFails) {
  // The script is told to draw into a folder that has no report.json: it tries (so it read
  // the word), fails with its own message, and the note says so. A run's files written
  // after the start are drawn: RunVerbTest.FiguresWhenMatplotlibIsThere.
  FigureProcess figures(dir_, true);
  const std::string note = figures.Draw();
  EXPECT_EQ(note.rfind("failed", 0), 0u) << note;
  EXPECT_TRUE(NoChildLeft());
}

}  // namespace
}  // namespace roughscan::app
