// ExperimentRecorder on frames whose classes, variances and edges are known by
// construction: the settled-frame scoring and confusion matrix, the survey averages, the
// located edges, and the checks against the template database.
#include "app/experiments.hpp"

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "app/verbs.hpp"
#include "core/base/calibration.hpp"
#include "core/classify/template_database.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fs::path TempDir() {
  const fs::path d = fs::temp_directory_path() / ("experiments_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Two classes, dirt at 1e-6 m^2 and grass at 4e-6 m^2 at every scale, spread 0.2.
fs::path WriteDatabase(const std::vector<double>& scales) {
  core::TemplateDatabase db;
  db.scales_m = scales;
  db.running_average_frames = 4;
  db.seeds = {900001, 900002};
  const std::vector<double> sd(scales.size(), 0.2);
  db.templates = {{core::SurfaceClass::kDirt,
                   1,
                   10,
                   std::vector<double>(scales.size(), std::log(1e-6)),
                   sd,
                   {},
                   {}},
                  {core::SurfaceClass::kGrass,
                   1,
                   10,
                   std::vector<double>(scales.size(), std::log(4e-6)),
                   sd,
                   {},
                   {}}};
  const fs::path p = TempDir() / "db.yaml";
  core::SaveTemplateDatabase(db, p);
  return p;
}

Scenario MakeScenario() {
  Scenario s;
  s.seed = 7;
  s.processing.scales_m = {0.05, 0.1};
  s.processing.running_average_frames = 4;
  s.classification.enabled = true;
  s.classification.templates = WriteDatabase(s.processing.scales_m).string();
  return s;
}

// A frame on `surface` at distance d whose per-frame variance is `v` at every scale and
// whose running average is `avg`.
eval::FrameScore Score(int i, const std::string& surface, double v, double avg) {
  eval::FrameScore f;
  f.frame = i;
  f.distance_m = 0.01 * i;
  f.true_class = surface;
  f.has_measurement = true;
  f.est_variance_m2 = {v, v};
  f.avg_variance_m2 = {avg, avg};
  f.true_variance_m2 = {v, v};
  return f;
}

core::FrameResult Result(double avg) {
  core::FrameResult r;
  r.has_measurement = true;
  r.average_variance_m2 = {avg, avg};
  r.instant_variance_m2 = {avg, avg};
  return r;
}

TEST(ExperimentsTest, ScoresOnlySettledFramesAndFillsTheConfusionMatrix) {
  // 10 dirt frames then 10 grass frames; the running average (K = 4) follows with a lag.
  // With K = 4 the grass frames 10..12 still hold dirt frames in their window: not
  // settled. The average is what the classifier sees: it says dirt until the average
  // crosses the geometric midpoint 2e-6 (frame 10: (3 + 4) / 4 = 1.75e-6, still dirt).
  const Scenario s = MakeScenario();
  ExperimentRecorder rec(s, {});
  ASSERT_TRUE(rec.classifying());
  std::vector<eval::FrameScore> frames;
  std::vector<double> window;
  core::Frame frame;
  frame.bgr = cv::Mat(40, 40, CV_8UC3, cv::Scalar(30, 60, 90));
  for (int i = 0; i < 20; ++i) {
    const std::string c = i < 10 ? "dirt" : "grass";
    const double v = i < 10 ? 1e-6 : 4e-6;
    window.push_back(v);
    if (window.size() > 4) window.erase(window.begin());
    double avg = 0;
    for (double w : window) avg += w / window.size();
    const core::FrameResult result = Result(avg);
    rec.OnFrame(frame, &result, {});
    frames.push_back(Score(i, c, v, avg));
  }
  rec.Annotate(frames);
  EXPECT_EQ(frames[5].est_class, "dirt");
  EXPECT_EQ(frames[19].est_class, "grass");
  EXPECT_EQ(frames[10].est_class, "dirt");
  EXPECT_EQ(frames[11].est_class, "grass");  // (2 + 8) / 4 = 2.5e-6
  EXPECT_GT(frames[5].class_confidence, 0.99);
  Json report = Json::object();
  rec.AddToReport(frames, TempDir(), report);
  const Json& c = report["classification"];
  // Settled: dirt frames 3..9 (7), grass frames 13..19 (7).
  EXPECT_EQ(c["frames_scored"], 14);
  EXPECT_DOUBLE_EQ(c["accuracy"].get<double>(), 1.0);
  EXPECT_EQ(c["frames_with_class"], 20);
  EXPECT_DOUBLE_EQ(c["accuracy_all_frames"].get<double>(), 19.0 / 20.0);  // frame 10
  EXPECT_EQ(c["confusion"][1][1], 7);                                     // dirt row, dirt column
  EXPECT_EQ(c["confusion"][2][2], 7);                                     // grass
  EXPECT_EQ(c["confusion_columns"].back(), "unknown");
  EXPECT_FALSE(c.contains("alternative"));  // no colour in the database
}

TEST(ExperimentsTest, SurveyIsTheRootOfTheMeanVariancePerClass) {
  Scenario s = MakeScenario();
  s.classification.enabled = false;
  s.experiment.survey = true;
  ExperimentRecorder rec(s, {});
  std::vector<eval::FrameScore> frames;
  frames.push_back(Score(0, "gravel", 1e-6, kNaN));
  frames.push_back(Score(1, "gravel", 3e-6, kNaN));
  frames.push_back(Score(2, "mulch", 4e-6, kNaN));
  frames.push_back(Score(3, "unknown", 1.0, kNaN));
  Json report = Json::object();
  rec.AddToReport(frames, TempDir(), report);
  const Json& sv = report["survey"];
  ASSERT_EQ(sv["classes"].size(), 2u);
  EXPECT_EQ(sv["classes"][0], "mulch");  // paper order: mulch before gravel
  EXPECT_EQ(sv["classes"][1], "gravel");
  EXPECT_NEAR(sv["estimated_std_m"][1][0].get<double>(), std::sqrt(2e-6), 1e-15);
  EXPECT_NEAR(sv["true_std_m"][0][1].get<double>(), 2e-3, 1e-15);
  EXPECT_EQ(sv["frames"][1], 2);
  // ln(sqrt(4e-6) / sqrt(2e-6)) = ln 2 / 2 at every scale.
  EXPECT_NEAR(sv["least_separated_max_log_ratio"].get<double>(), 0.5 * std::log(2.0), 1e-12);
}

TEST(ExperimentsTest, SurveyMedianFrameIsTheRootOfTheMedianVariance) {
  // Three gravel frames at 1, 3 and 20 (x 1e-6 m^2): the paper's mean is 8e-6, the
  // typical frame 3e-6; the truth (equal here) gets the same two statistics. Equal
  // variance at both scales: slope 0.
  Scenario s = MakeScenario();
  s.classification.enabled = false;
  s.experiment.survey = true;
  ExperimentRecorder rec(s, {});
  std::vector<eval::FrameScore> frames = {Score(0, "gravel", 1e-6, kNaN),
                                          Score(1, "gravel", 3e-6, kNaN),
                                          Score(2, "gravel", 20e-6, kNaN)};
  Json report = Json::object();
  rec.AddToReport(frames, TempDir(), report);
  const Json& sv = report["survey"];
  EXPECT_NEAR(sv["estimated_std_m"][0][0].get<double>(), std::sqrt(8e-6), 1e-15);
  const Json& med = sv["median_frame"];
  EXPECT_NEAR(med["estimated_std_m"][0][1].get<double>(), std::sqrt(3e-6), 1e-15);
  EXPECT_NEAR(med["true_std_m"][0][0].get<double>(), std::sqrt(3e-6), 1e-15);
  EXPECT_NEAR(med["small_scale_log_slope"][0].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(sv["true_small_scale_log_slope"][0].get<double>(), 0.0, 1e-12);
}

TEST(ExperimentsTest, BoundaryLocatesThePathEdgesOfTheClassMap) {
  Scenario s = MakeScenario();
  s.classification.enabled = false;
  s.experiment.edges = 2;
  s.experiment.edge_scale_m = 0.1;
  ExperimentRecorder rec(s, {});
  // A path on frames 40..69, seen through the K = 4 running average the pipeline reports.
  std::vector<eval::FrameScore> frames;
  std::vector<double> window;
  for (int i = 0; i < 100; ++i) {
    const bool path = i >= 40 && i < 70;
    const double v = path ? 1e-6 : 1e-5;
    window.push_back(v);
    if (window.size() > 4) window.erase(window.begin());
    double avg = 0;
    for (double w : window) avg += w / window.size();
    frames.push_back(Score(i, path ? "dirt" : "grass", v, avg));
  }
  Json report = Json::object();
  rec.AddToReport(frames, TempDir(), report);
  const Json& b = report["boundary"];
  // The averaged curve lags by (K - 1) / 2 frames; the rule models the average, so the
  // edges come out where the class map has them, as does the per-frame log fit.
  ASSERT_EQ(b["true_edges_m"].size(), 2u);
  EXPECT_NEAR(b["true_edges_m"][0].get<double>(), 0.395, 1e-12);
  EXPECT_NEAR(b["true_edges_m"][1].get<double>(), 0.695, 1e-12);
  EXPECT_NEAR(b["edge_error_m"][0].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(b["edge_error_m"][1].get<double>(), 0.0, 1e-12);
  EXPECT_TRUE(b["within_tolerance"].get<bool>());
  EXPECT_NEAR(b["segment_std_m"][1].get<double>(), 1e-3, 1e-12);
  EXPECT_NEAR(b["per_frame_log_fit"]["edge_error_m"][1].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(b["true_curve"]["edge_error_m"][0].get<double>(), 0.0, 1e-12);
}

std::string RecorderError(const Scenario& s) {
  try {
    ExperimentRecorder rec(s, {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ExperimentsTest, RefusesTemplateSeedsOtherScalesAndAnEdgeScaleNotMeasured) {
  Scenario s = MakeScenario();
  s.seed = 900002;
  EXPECT_NE(RecorderError(s).find("seed 900002 was used to build the templates"),
            std::string::npos);
  s = MakeScenario();
  s.processing.scales_m = {0.05, 0.2};
  EXPECT_NE(RecorderError(s).find("were built for scales_m [0.05, 0.1] but processing.scales_m is "
                                  "[0.05, 0.2]"),
            std::string::npos);
  s = MakeScenario();
  s.processing.stripe_signal = core::StripeSignal::kRedGreen;
  EXPECT_NE(RecorderError(s).find("were built with processing.stripe_signal 'red' but this run has "
                                  "'red-green'"),
            std::string::npos);
  s = MakeScenario();
  s.processing.reject_weak_rows = true;
  EXPECT_NE(RecorderError(s).find("processing.reject_weak_rows 'false' but this run has 'true'"),
            std::string::npos);
  s = MakeScenario();
  s.processing.running_average_frames = 5;  // the database's signatures average 4 frames
  EXPECT_NE(RecorderError(s).find("were built with running_average_frames 4 but "
                                  "processing.running_average_frames is 5; set it to 4"),
            std::string::npos);
  s = MakeScenario();
  s.processing.despike = core::Despike::kHampel;
  EXPECT_NE(RecorderError(s).find("processing.despike 'none' but this run has 'hampel'"),
            std::string::npos);
  s = MakeScenario();
  s.classification.colour = true;
  EXPECT_NE(RecorderError(s).find("no colour statistics"), std::string::npos);
  s = MakeScenario();
  s.experiment.edges = 2;
  s.experiment.edge_scale_m = 0.07;
  EXPECT_NE(RecorderError(s).find("'experiment.edge_scale_m' must be one of processing.scales_m"),
            std::string::npos);
}

TEST(ExperimentsTest, ColourAverageIsTheMeanOfTheLastKCues) {
  ColourAverage avg(2);
  core::ColourFeatures out;
  EXPECT_FALSE(avg.Mean(out));
  avg.Add({0.1, 0.2, 0.3});
  avg.Add({kNaN, kNaN, kNaN});  // no cue: skipped
  avg.Add({0.3, 0.4, 0.5});
  avg.Add({0.5, 0.6, 0.7});
  ASSERT_TRUE(avg.Mean(out));
  EXPECT_NEAR(out[0], 0.4, 1e-12);
  EXPECT_NEAR(out[2], 0.6, 1e-12);
  // The frame colour leaves out the stripe windows' columns.
  cv::Mat img(30, 60, CV_8UC3, cv::Scalar(20, 40, 60));
  img(cv::Rect(20, 0, 10, 30)).setTo(cv::Scalar(10, 10, 200));
  ASSERT_TRUE(MeasureFrameColour(img, {cv::Rect(20, 5, 10, 10)}, out));
  EXPECT_NEAR(out[0], 0.5, 1e-12);
}

}  // namespace
}  // namespace roughscan::app
