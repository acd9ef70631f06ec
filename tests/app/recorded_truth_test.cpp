// app/recorded_truth.hpp on a truth.jsonl written by hand: a recorded query is answered
// exactly, other positions by linear interpolation of the kept samples (a linear true
// profile comes back exactly; outside the samples or next to a NaN sample: NaN), the frame
// is chosen by index, and a bad line other than a cut last one names the file and line.
#include "app/recorded_truth.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "app/verbs.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;

// Frame 7: one stripe, samples z = 2 y at y = -0.01 + 0.001 k (k = 0..20, NaN at k = 15), a
// recorded query at {0.0001, 0.0002} answered {5, 6}; then a cut last line.
fs::path WriteTruth(const std::string& extra_line = "") {
  const fs::path dir = fs::temp_directory_path() / ("recorded_truth_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string z;
  for (int k = 0; k <= 20; ++k) {
    if (k > 0) z += ',';
    z += k == 15 ? std::string("null") : std::to_string(2.0 * (-0.01 + 0.001 * k));
  }
  std::ofstream(dir / kTruthFileName)
      << extra_line
      << R"({"frame":7,"distance_m":0.5,"true_shift_px":1.5,"class":"gravel","pose":[1,2,0.1],)"
      << R"("stripes":[{"lateral_m":[0.001,null],"height_m":[0.002,null],"lit":[1,0],)"
      << R"("visible":[1,0],"col_px":[100.5,null],"profile_y0_m":-0.01,"profile_dy_m":0.001,)"
      << R"("profile_z_m":[)" << z << R"(]}],"queries":[{"stripe":0,"lateral_m":[0.0001,0.0002],)"
      << R"("height_m":[5,6]}]})"
      << "\n{\"frame\":8,\"dist";
  return dir;
}

TEST(RecordedTruthTest, AnswersQueriesExactlyAndInterpolatesTheRest) {
  const fs::path dir = WriteTruth();
  RecordedTruth truth(dir);
  EXPECT_EQ(truth.frames(), 1u);  // the cut last line is skipped
  core::Frame frame;
  frame.index = 7;
  truth.OnFrame(frame, nullptr, {});
  EXPECT_EQ(truth.truth().distance_m, 0.5);
  EXPECT_EQ(truth.truth().class_under_stripe, core::SurfaceClass::kGravel);
  ASSERT_EQ(truth.truth().stripes.size(), 1u);
  EXPECT_EQ(truth.truth().stripes[0].col_px[0], 100.5);
  EXPECT_TRUE(std::isnan(truth.truth().stripes[0].col_px[1]));
  std::vector<double> h;
  truth.TrueProfile(0, {0.0001, 0.0002}, h);
  EXPECT_EQ(h, (std::vector<double>{5.0, 6.0}));
  truth.TrueProfile(0, {-0.0095, 0.0021, 0.0045, 0.011, -0.02}, h);
  EXPECT_NEAR(h[0], -0.019, 1e-12);
  EXPECT_NEAR(h[1], 0.0042, 1e-12);
  EXPECT_TRUE(std::isnan(h[2]));  // next to the NaN sample at 0.005
  EXPECT_TRUE(std::isnan(h[3]));  // beyond the last sample
  EXPECT_TRUE(std::isnan(h[4]));  // before the first
  // A frame the recording has no truth for: no stripes, NaN heights.
  frame.index = 9;
  truth.OnFrame(frame, nullptr, {});
  EXPECT_TRUE(truth.truth().stripes.empty());
  truth.TrueProfile(0, {0.0}, h);
  EXPECT_TRUE(std::isnan(h[0]));
  fs::remove_all(dir);
}

TEST(RecordedTruthTest, BadLineNamesTheFileAndLine) {
  const fs::path dir = WriteTruth("{\"frame\":1}\n");
  try {
    RecordedTruth truth(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind((dir / kTruthFileName).string() + ":1: ", 0), 0u) << what;
    EXPECT_NE(what.find("distance_m"), std::string::npos) << what;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::app
