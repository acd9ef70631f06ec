// Numerical guards (issue 9): frames that hold no measurable stripe — all dark, all
// saturated, the ground without the laser line — give the pipeline's defined "no
// measurement" state (has_measurement false, NaN variances that never enter the running
// average), are counted in the report, and no NaN or inf reaches report.json or
// series.csv. The frames are analytic (tests/core/measure/synthetic_frames.hpp), so a measured
// frame can be told from a no-measurement one without a simulator; the last test runs the
// real executable with the stripe drowned by direct sun.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/report.hpp"
#include "app/scenario.hpp"
#include "core/measure/pipeline.hpp"
#include "eval/scoring.hpp"
#include "tests/core/measure/synthetic_frames.hpp"
#include "tests/reliability/run_roughscan.hpp"

namespace roughscan::reliability {
namespace {

namespace fs = std::filesystem;
using core::testing::RenderFrame;
using core::testing::StripeSpec;

double Bumps(double y) { return 0.003 * std::sin(y / 0.017); }

// The kinds of frame fed to the pipeline.
enum class Kind { kGood, kDark, kSaturated, kNoStripe };

cv::Mat MakeImage(const core::Calibration& cal, Kind kind, double travel_m) {
  cv::Mat bgr;
  StripeSpec stripe;
  stripe.height_of_lateral = Bumps;
  switch (kind) {
    case Kind::kDark:
      return cv::Mat(cal.camera.height_px, cal.camera.width_px, CV_8UC3, cv::Scalar::all(0));
    case Kind::kSaturated:
      return cv::Mat(cal.camera.height_px, cal.camera.width_px, CV_8UC3, cv::Scalar::all(255));
    case Kind::kNoStripe:
      stripe.amplitude = 0.0;  // the ground, moving, without the laser line
      break;
    case Kind::kGood:
      break;
  }
  RenderFrame(cal, travel_m, stripe, bgr);
  return bgr;
}

// Every number in a JSON document is finite (nlohmann writes NaN as null, but a report
// must not rely on that by accident: the parse of the dump rejects NaN/Infinity tokens).
void ExpectAllFinite(const nlohmann::json& j, const std::string& where = "") {
  if (j.is_number_float()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  }
  if (j.is_array() || j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it)
      ExpectAllFinite(*it, where + "/" + (j.is_object() ? it.key() : std::string("[]")));
}

struct Sequence {
  std::vector<bool> measured;
  eval::Scorer scorer;
};

// Runs the pipeline over `kinds` (one frame each, the ground moving 5 mm per frame) and
// scores every frame without truth, as the run loop does for a hardware backend.
Sequence RunKinds(const std::vector<Kind>& kinds, const core::ProcessingConfig& pc = {}) {
  const core::Calibration cal = core::DefaultCalibration();
  core::RoughnessPipeline pipeline(cal, pc);
  Sequence seq{{}, eval::Scorer(pc.scales_m, pc.running_average_frames)};
  for (std::size_t f = 0; f < kinds.size(); ++f) {
    core::Frame frame;
    frame.bgr = MakeImage(cal, kinds[f], 0.005 * static_cast<double>(f));
    frame.index = static_cast<std::int64_t>(f);
    frame.time_s = 0.1 * static_cast<double>(f);
    const core::FrameResult& r = pipeline.Step(frame);
    seq.measured.push_back(r.has_measurement);
    // The defined no-measurement state: NaN instant variances, no stripe rows.
    if (!r.has_measurement) {
      for (double v : r.instant_variance_m2) EXPECT_TRUE(std::isnan(v)) << "frame " << f;
    }
    // The running average holds only finite values or NaN, never inf.
    for (double v : r.average_variance_m2) EXPECT_FALSE(std::isinf(v)) << "frame " << f;
    seq.scorer.Add(r, frame.index, frame.time_s, std::nan(""), {}, eval::RowScore{}, false,
                   std::nan(""), "unknown", 0.1, 0.0);
  }
  return seq;
}

TEST(NumericalGuardsTest, DarkFramesAreNoMeasurement) {
  const Sequence s = RunKinds({Kind::kDark, Kind::kDark, Kind::kDark, Kind::kDark});
  for (bool m : s.measured) EXPECT_FALSE(m);
}

TEST(NumericalGuardsTest, SaturatedFramesAreNoMeasurement) {
  const Sequence s = RunKinds({Kind::kSaturated, Kind::kSaturated, Kind::kSaturated});
  for (bool m : s.measured) EXPECT_FALSE(m);
}

TEST(NumericalGuardsTest, StillGroundWithoutStripeIsNoMeasurement) {
  // Two identical frames of the ground without the laser: the difference is zero.
  const core::Calibration cal = core::DefaultCalibration();
  core::RoughnessPipeline pipeline(cal, core::ProcessingConfig{});
  for (int f = 0; f < 3; ++f) {
    core::Frame frame;
    frame.bgr = MakeImage(cal, Kind::kNoStripe, 0.0);
    frame.index = f;
    EXPECT_FALSE(pipeline.Step(frame).has_measurement) << "frame " << f;
  }
}

TEST(NumericalGuardsTest, MovingGroundWithoutStripeIsNoMeasurementWhenWeakRowsAreRejected) {
  // With the paper's no-threshold maximum every row has a "stripe"; rejecting weak rows
  // (confidence below 0.2) leaves too few rows for any window, so the frame is refused.
  core::ProcessingConfig pc;
  pc.reject_weak_rows = true;
  const Sequence s = RunKinds({Kind::kNoStripe, Kind::kNoStripe, Kind::kNoStripe}, pc);
  for (bool m : s.measured) EXPECT_FALSE(m);
}

TEST(NumericalGuardsTest, MeasurementResumesAfterBadFramesAndTheReportCountsThem) {
  // good x3, dark x2, saturated x2, good x3: the first frame of each good run has no
  // previous frame to difference against; a good frame after a saturated one differences
  // against a flat image, which still shows the stripe.
  const std::vector<Kind> kinds{Kind::kGood, Kind::kGood,      Kind::kGood,      Kind::kDark,
                                Kind::kDark, Kind::kSaturated, Kind::kSaturated, Kind::kGood,
                                Kind::kGood, Kind::kGood};
  Sequence s = RunKinds(kinds);
  EXPECT_FALSE(s.measured[0]);
  EXPECT_TRUE(s.measured[1]);
  EXPECT_TRUE(s.measured[2]);
  for (int f = 4; f <= 6; ++f) EXPECT_FALSE(s.measured[f]) << "frame " << f;
  EXPECT_TRUE(s.measured[8]);
  EXPECT_TRUE(s.measured[9]);
  int measured = 0;
  for (bool m : s.measured) measured += m;

  const eval::RunScores scores = s.scorer.Finish();
  EXPECT_EQ(scores.measured_frames, measured);
  EXPECT_EQ(scores.no_measurement_frames, static_cast<std::int64_t>(kinds.size()) - measured);
  app::Scenario scenario;
  const app::Json report = app::BuildReport(scenario, scores);
  const nlohmann::json parsed = nlohmann::json::parse(report.dump());
  ExpectAllFinite(parsed);
  EXPECT_EQ(parsed["measurement"]["no_measurement_frames"].get<int>(),
            static_cast<int>(kinds.size()) - measured);
  // The roughness of the measured frames is there (finite numbers, not null).
  for (const auto& v : parsed["roughness"]["estimated_std_m"]) EXPECT_TRUE(v.is_number());
  // series.csv: no "nan"/"inf" cells; a frame without a measurement has empty cells.
  const std::string csv = app::SeriesCsv(s.scorer.scales_m(), s.scorer.frames());
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_EQ(csv.find("inf"), std::string::npos);
}

TEST(NumericalGuardsTest, AllBadRunGivesNullsAndCountsNotNaN) {
  Sequence s = RunKinds({Kind::kDark, Kind::kSaturated, Kind::kDark, Kind::kSaturated});
  const eval::RunScores scores = s.scorer.Finish();
  EXPECT_EQ(scores.measured_frames, 0);
  EXPECT_EQ(scores.no_measurement_frames, 4);
  const nlohmann::json parsed =
      nlohmann::json::parse(app::BuildReport(app::Scenario{}, scores).dump());
  ExpectAllFinite(parsed);
  for (const auto& v : parsed["roughness"]["estimated_std_m"]) EXPECT_TRUE(v.is_null());
}

TEST(NumericalGuardsTest, StripeDrownedBySunIsCountedAndTheReportHasNoNaN) {
  ASSERT_FALSE(std::string(ROUGHSCAN_EXE).empty()) << "no roughscan binary in this build";
  const fs::path dir =
      fs::temp_directory_path() / ("roughscan_guards_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // 1 mW in 1000 W/m^2 direct sun (the paper: the stripe vanishes), and a dark run (no
  // sun, no sky, laser at minimum power).
  const std::string scenario = std::string(ROUGHSCAN_SOURCE_DIR) + "/scenarios/quickstart.yaml";
  const ProcessResult r = RunRoughscan(
      {"run", scenario, "--frames", "6", "--quiet", "--no-figures", "--out", "sun", "--set",
       "lighting.sun.irradiance_w_m2=1000", "--set", "lighting.sun.elevation_deg=60"},
      dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(ReadText(dir / "sun" / "report.json"));
  ExpectAllFinite(report);
  const auto frames = report["frames"].get<int>();
  const auto measured = report["measurement"]["measured_frames"].get<int>();
  const auto none = report["measurement"]["no_measurement_frames"].get<int>();
  EXPECT_EQ(measured + none, frames);
  // The stripe is hardly found: far below the shade run's near-complete detection.
  EXPECT_LT(report["profile"]["detected_fraction"].get<double>(), 0.5);
  const std::string csv = ReadText(dir / "sun" / "series.csv");
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_EQ(csv.find("inf"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::reliability
