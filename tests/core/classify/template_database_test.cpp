// Template database: file round trip, error messages, and the accumulator's statistics
// against values computed by hand.
#include "core/classify/template_database.hpp"

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace roughscan::core {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

fs::path TempDir() {
  const fs::path dir =
      fs::temp_directory_path() / ("template_database_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

TemplateDatabase Example() {
  TemplateDatabase db;
  db.scales_m = {0.01, 0.05, 0.1};
  db.running_average_frames = 20;
  db.detrend = "huber";
  db.extraction = "parabola";
  db.stripe_signal = "red-green";
  db.reject_weak_rows = true;
  db.weak_row_confidence = 0.35;
  db.colour_features = {"chroma_r", "chroma_g"};
  db.built_with = "roughscan templates build --seeds 900001-900002";
  db.seeds = {900001, 900002, 18446744073709551615ull};
  db.templates = {{SurfaceClass::kGrass,
                   2,
                   400,
                   {-12.5, -10.25, kNaN},
                   {0.5, 0.25, kNaN},
                   {0.3, 0.45},
                   {0.01, 0.02}},
                  {SurfaceClass::kCoarseGravel,
                   2,
                   380,
                   {-14.0, -9.5, -8.75},
                   {0.3, 0.2, 0.1},
                   {0.36, 0.33},
                   {0.005, 0.004}}};
  return db;
}

void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string LoadError(const fs::path& p) {
  try {
    LoadTemplateDatabase(p);
  } catch (const TemplateDatabaseError& e) {
    return e.what();
  }
  return "";
}

TEST(TemplateDatabaseTest, RoundTripsEveryField) {
  const fs::path file = TempDir() / "db.yaml";
  const TemplateDatabase a = Example();
  SaveTemplateDatabase(a, file);
  const TemplateDatabase b = LoadTemplateDatabase(file);
  EXPECT_EQ(b.version, 1);
  EXPECT_EQ(b.scales_m, a.scales_m);
  EXPECT_EQ(b.running_average_frames, 20);
  EXPECT_EQ(b.detrend, "huber");
  EXPECT_EQ(b.extraction, "parabola");
  EXPECT_EQ(b.stripe_signal, "red-green");
  EXPECT_TRUE(b.reject_weak_rows);
  EXPECT_DOUBLE_EQ(b.weak_row_confidence, 0.35);
  EXPECT_EQ(b.colour_features, a.colour_features);
  EXPECT_EQ(b.built_with, a.built_with);
  EXPECT_EQ(b.seeds, a.seeds);  // 64-bit seeds survive
  ASSERT_EQ(b.templates.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& x = a.templates[i];
    const auto& y = b.templates[i];
    EXPECT_EQ(y.surface, x.surface);
    EXPECT_EQ(y.runs, x.runs);
    EXPECT_EQ(y.signatures, x.signatures);
    for (std::size_t k = 0; k < x.ln_variance_mean.size(); ++k) {
      if (std::isnan(x.ln_variance_mean[k])) {
        EXPECT_TRUE(std::isnan(y.ln_variance_mean[k]));
        EXPECT_TRUE(std::isnan(y.ln_variance_std[k]));
      } else {
        EXPECT_DOUBLE_EQ(y.ln_variance_mean[k], x.ln_variance_mean[k]);
        EXPECT_DOUBLE_EQ(y.ln_variance_std[k], x.ln_variance_std[k]);
      }
    }
    EXPECT_EQ(y.colour_mean, x.colour_mean);
    EXPECT_EQ(y.colour_std, x.colour_std);
  }
  EXPECT_NE(b.Find(SurfaceClass::kGrass), nullptr);
  EXPECT_EQ(b.Find(SurfaceClass::kDirt), nullptr);
  EXPECT_FALSE(fs::exists(file.string() + ".tmp.yaml"));
}

TEST(TemplateDatabaseTest, RoundTripsDespikeSettingsAndConfidenceTemperatures) {
  const fs::path file = TempDir() / "db_despike.yaml";
  TemplateDatabase a = Example();
  a.despike = "hampel";
  a.despike_half_width_rows = 4;
  a.despike_threshold = 2.5;
  a.despike_floor_m = 0.002;
  a.confidence_temperatures = {{SignatureDistance::kGaussian, true, 1.0, 0.05, 37.5, 2800, 0.996},
                               {SignatureDistance::kZScored, false, 2.0, 0.1, 3.25, 1400, 0.8}};
  SaveTemplateDatabase(a, file);
  const TemplateDatabase b = LoadTemplateDatabase(file);
  EXPECT_EQ(b.despike, "hampel");
  EXPECT_EQ(b.despike_half_width_rows, 4);
  EXPECT_DOUBLE_EQ(b.despike_threshold, 2.5);
  EXPECT_DOUBLE_EQ(b.despike_floor_m, 0.002);
  ASSERT_EQ(b.confidence_temperatures.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& x = a.confidence_temperatures[i];
    const auto& y = b.confidence_temperatures[i];
    EXPECT_EQ(y.distance, x.distance);
    EXPECT_EQ(y.colour, x.colour);
    EXPECT_DOUBLE_EQ(y.colour_weight, x.colour_weight);
    EXPECT_DOUBLE_EQ(y.min_log_spread, x.min_log_spread);
    EXPECT_DOUBLE_EQ(y.temperature, x.temperature);
    EXPECT_EQ(y.signatures, x.signatures);
    EXPECT_DOUBLE_EQ(y.held_out_accuracy, x.held_out_accuracy);
  }
  // A database without the keys (every file before them, e.g. the shipped database for the
  // paper's processing, built in session 2) reads as no despiking, T = 1. Each test runs in
  // its own process under ctest, so no other test's file can stand in for it.
  const TemplateDatabase c = LoadTemplateDatabase(fs::path(ROUGHSCAN_SOURCE_DIR) / "assets" /
                                                  "templates" / "surfaces_paper.yaml");
  EXPECT_EQ(c.despike, "none");
  EXPECT_TRUE(c.confidence_temperatures.empty());
}

TEST(TemplateDatabaseTest, NamesTheFileAndKeyAtFault) {
  const fs::path dir = TempDir();
  EXPECT_NE(LoadError(dir / "absent.yaml").find("absent.yaml: template database not found"),
            std::string::npos);

  const fs::path p = dir / "bad.yaml";
  Write(p, "%YAML:1.0\n---\nformat: \"something-else\"\nversion: 1\n");
  EXPECT_NE(
      LoadError(p).find("'format' must be 'roughscan-surface-templates', got 'something-else'"),
      std::string::npos);

  Write(p, "%YAML:1.0\n---\nformat: \"roughscan-surface-templates\"\nversion: 7\n");
  EXPECT_NE(LoadError(p).find("version 7 is not supported"), std::string::npos);

  const std::string head =
      "%YAML:1.0\n---\nformat: \"roughscan-surface-templates\"\nversion: 1\n"
      "scales_m: [0.01, 0.1]\nrunning_average_frames: 20\ndetrend: ls\nextraction: max\n";
  Write(p, head);
  EXPECT_NE(LoadError(p).find("bad.yaml: missing key 'templates'"), std::string::npos);

  Write(p, head +
               "templates:\n  - { class: tarmac, signatures: 3, ln_variance_mean: [1, 2], "
               "ln_variance_std: [1, 1] }\n");
  EXPECT_NE(LoadError(p).find("templates[0]: 'class' names no surface class: 'tarmac'"),
            std::string::npos);

  Write(p, head +
               "templates:\n  - { class: dirt, signatures: 3, ln_variance_mean: [1, 2, 3], "
               "ln_variance_std: [1, 1, 1] }\n");
  EXPECT_NE(LoadError(p).find("templates[0] (dirt): ln_variance_mean/std must have 2 values"),
            std::string::npos);

  Write(p, head +
               "templates:\n  - { class: dirt, signatures: 3, ln_variance_mean: [1, 2], "
               "ln_variance_std: [1, -1] }\n");
  EXPECT_NE(LoadError(p).find("ln_variance_std must be >= 0"), std::string::npos);

  Write(p, head +
               "templates:\n  - { class: dirt, signatures: 3, ln_variance_mean: [1, 2], "
               "ln_variance_std: [1, 1] }\n  - { class: dirt, signatures: 3, "
               "ln_variance_mean: [1, 2], ln_variance_std: [1, 1] }\n");
  EXPECT_NE(LoadError(p).find("templates[1] (dirt): class listed twice"), std::string::npos);

  Write(p, head + "seeds: [\"12x\"]\ntemplates: []\n");
  EXPECT_NE(LoadError(p).find("'seeds' must hold decimal seeds, got '12x'"), std::string::npos);
}

TEST(TemplateDatabaseTest, FileWithoutStripeSettingsReadsAsThePapersRedChannel) {
  // Databases written before stripe_signal and weak-row rejection existed were built with
  // the red channel and no rejection; reading one must say so.
  const fs::path p = TempDir() / "v1.yaml";
  Write(p,
        "%YAML:1.0\n---\nformat: \"roughscan-surface-templates\"\nversion: 1\n"
        "scales_m: [0.01, 0.1]\nrunning_average_frames: 20\ndetrend: ls\nextraction: max\n"
        "templates:\n  - { class: dirt, signatures: 3, ln_variance_mean: [1, 2], "
        "ln_variance_std: [1, 1] }\n");
  const TemplateDatabase db = LoadTemplateDatabase(p);
  EXPECT_EQ(db.stripe_signal, "red");
  EXPECT_FALSE(db.reject_weak_rows);
  EXPECT_EQ(db.extraction, "max");
}

TEST(TemplateDatabaseTest, AccumulatorSplitsARunsCommonOffsetFromTheSpreadWithinRuns) {
  // Two runs of two signatures, two scales. ln variances: run 0 (1, 11), (3, 13); run 1
  // (5, 15), (7, 17): mean (4, 14); run offsets -2 and +2 (common std sqrt(8)); what is
  // left, -1, 1, -1, 1 at each scale, has sample std sqrt(4 / 3). Without runs the same
  // signatures give the plain spread (sd of 1, 3, 5, 7 = sqrt(20 / 3)) and no common std.
  TemplateAccumulator with_runs({0.02, 0.1}, 0), without({0.02, 0.1}, 0);
  const double y[4][2] = {{1, 11}, {3, 13}, {5, 15}, {7, 17}};
  for (int i = 0; i < 4; ++i) {
    const std::vector<double> v{std::exp(y[i][0]), std::exp(y[i][1])};
    with_runs.Add(SurfaceClass::kGravel, v, {}, i / 2);
    without.Add(SurfaceClass::kGravel, v, {});
  }
  const SurfaceTemplate a = with_runs.Finish().at(0), b = without.Finish().at(0);
  EXPECT_NEAR(a.ln_variance_mean[0], 4.0, 1e-12);
  EXPECT_NEAR(a.ln_variance_common_std, std::sqrt(8.0), 1e-12);
  EXPECT_NEAR(a.ln_variance_std[0], std::sqrt(4.0 / 3.0), 1e-12);
  EXPECT_NEAR(a.ln_variance_std[1], std::sqrt(4.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(b.ln_variance_common_std, 0.0);
  EXPECT_NEAR(b.ln_variance_std[0], std::sqrt(20.0 / 3.0), 1e-12);
  // It survives the file.
  TemplateDatabase db = Example();
  db.templates[0].ln_variance_common_std = 0.375;
  const fs::path file = TempDir() / "db_common.yaml";
  SaveTemplateDatabase(db, file);
  EXPECT_DOUBLE_EQ(LoadTemplateDatabase(file).templates[0].ln_variance_common_std, 0.375);
}

TEST(TemplateDatabaseTest, AccumulatorGivesMeanAndSampleSpreadOfLogVariance) {
  // ln variances 1, 2, 3 at scale 0 -> mean 2, sample sd 1; scale 1 sees one NaN and
  // values 4, 6 -> mean 5, sd sqrt(2). Colour 0.2, 0.4, 0.6 -> mean 0.4, sd 0.2.
  TemplateAccumulator acc({0.02, 0.1}, 1);
  acc.Add(SurfaceClass::kMulch, std::vector<double>{std::exp(1.0), std::exp(4.0)},
          std::vector<double>{0.2});
  acc.Add(SurfaceClass::kMulch, std::vector<double>{std::exp(2.0), kNaN}, std::vector<double>{0.4});
  acc.Add(SurfaceClass::kMulch, std::vector<double>{std::exp(3.0), std::exp(6.0)},
          std::vector<double>{0.6});
  acc.Add(SurfaceClass::kSmooth, std::vector<double>{0.0, 1e-8}, std::vector<double>{0.5});
  acc.CountRun(SurfaceClass::kMulch);
  acc.CountRun(SurfaceClass::kMulch);
  EXPECT_EQ(acc.signatures(SurfaceClass::kMulch), 3);
  EXPECT_EQ(acc.signatures(SurfaceClass::kDirt), 0);
  const auto t = acc.Finish();
  ASSERT_EQ(t.size(), 2u);  // paper order: smooth first
  EXPECT_EQ(t[0].surface, SurfaceClass::kSmooth);
  // A zero variance is floored, one signature has zero spread.
  EXPECT_DOUBLE_EQ(t[0].ln_variance_mean[0], std::log(kSignatureVarianceFloor_m2));
  EXPECT_DOUBLE_EQ(t[0].ln_variance_std[1], 0.0);
  const SurfaceTemplate& m = t[1];
  EXPECT_EQ(m.surface, SurfaceClass::kMulch);
  EXPECT_EQ(m.runs, 2);
  EXPECT_EQ(m.signatures, 3);
  EXPECT_NEAR(m.ln_variance_mean[0], 2.0, 1e-12);
  EXPECT_NEAR(m.ln_variance_std[0], 1.0, 1e-12);
  EXPECT_NEAR(m.ln_variance_mean[1], 5.0, 1e-12);
  EXPECT_NEAR(m.ln_variance_std[1], std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(m.colour_mean[0], 0.4, 1e-12);
  EXPECT_NEAR(m.colour_std[0], 0.2, 1e-12);
  EXPECT_THROW(acc.Add(SurfaceClass::kMulch, std::vector<double>{1.0}, std::vector<double>{0.1}),
               std::invalid_argument);
}

TEST(TemplateDatabaseTest, ConditionsRecordRoundTripsInVersion2) {
  const fs::path file = TempDir() / "db_v2.yaml";
  TemplateDatabase a = Example();
  a.version = 2;
  a.colour_features = {"log_rg", "log_bg"};
  a.roughness_signature = RoughnessSignature::kCorrected;
  a.roughness_floor_m2 = 2.5e-9;
  a.conditions = {{"shade", {}, 4},
                  {"sun300", {"lighting.sun.irradiance_w_m2=300", "sensor.laser.power_mw=50"}, 4},
                  {"high", {"head_height_scale=1.2"}, 2}};
  ConfidenceTemperature t;
  t.temperature = 3.5;
  t.held_out = "condition";
  t.unknown_mean_z2 = 12.25;
  t.confidence_logistic = {-1.5, 0.75, -0.25};
  t.reliability_mean_z2 = {0.5, 1.25};
  t.reliability_right = {0.996, 0.75};
  a.confidence_temperatures = {t};
  SaveTemplateDatabase(a, file);
  const TemplateDatabase b = LoadTemplateDatabase(file);
  EXPECT_EQ(b.version, 2);
  EXPECT_EQ(b.conditions, a.conditions);
  EXPECT_EQ(b.roughness_signature, RoughnessSignature::kCorrected);
  EXPECT_DOUBLE_EQ(b.roughness_floor_m2, 2.5e-9);
  ASSERT_EQ(b.confidence_temperatures.size(), 1u);
  EXPECT_EQ(b.confidence_temperatures[0].held_out, "condition");
  EXPECT_DOUBLE_EQ(b.confidence_temperatures[0].unknown_mean_z2, 12.25);
  EXPECT_EQ(b.confidence_temperatures[0].confidence_logistic, t.confidence_logistic);
  EXPECT_EQ(b.confidence_temperatures[0].reliability_mean_z2, t.reliability_mean_z2);
  EXPECT_EQ(b.confidence_temperatures[0].reliability_right, t.reliability_right);

  // Without its conditions record a version-2 file is refused, naming file and key.
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto from = text.find("conditions:");
  const auto to = text.find("confidence_temperatures:");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  const fs::path cut = TempDir() / "db_v2_cut.yaml";
  Write(cut, text.substr(0, from) + text.substr(to));
  EXPECT_EQ(LoadError(cut), cut.string() +
                                ": missing key 'conditions' (the conditions the "
                                "templates were built in; version 2 requires it)");
  // A reliability curve that rises is refused, naming the entry.
  const std::string first = "9.9600000000000000e-01";  // reliability_right[0] as written
  const auto at = text.find(first);
  ASSERT_NE(at, std::string::npos);
  const fs::path rising = TempDir() / "db_v2_rising.yaml";
  Write(rising, text.substr(0, at) + "0.5" + text.substr(at + first.size()));
  EXPECT_EQ(LoadError(rising), rising.string() +
                                   ": confidence_temperatures[0]: 'reliability_right' must be in "
                                   "[0, 1] and not increasing (entry 1)");
  // An unknown key anywhere is refused, naming it.
  const fs::path extra = TempDir() / "db_v2_extra.yaml";
  Write(extra, text + "lighting: 3\n");
  EXPECT_EQ(LoadError(extra), extra.string() + ": unknown key 'lighting'");
}

TEST(TemplateDatabaseTest, CorrectedSignatureSubtractsTheFloorAboveItsClamp) {
  const std::vector<double> v{4e-6, 1e-8, kNaN, 3e-6};
  const std::vector<double> f{1e-6, 2e-8, 1e-6, kNaN};
  std::vector<double> out(4);
  SignatureVariances(RoughnessSignature::kCorrected, 1e-9, v, f, out);
  EXPECT_DOUBLE_EQ(out[0], 3e-6);
  EXPECT_DOUBLE_EQ(out[1], 1e-9);  // below the floor: clamped
  EXPECT_TRUE(std::isnan(out[2]));
  EXPECT_DOUBLE_EQ(out[3], 3e-6);  // no floor measured: nothing subtracted
  SignatureVariances(RoughnessSignature::kRaw, 1e-9, v, f, out);
  EXPECT_DOUBLE_EQ(out[1], 1e-8);
  // The window's mean floor skips missing values per scale; the median of v - F is not
  // moved by one spoiled frame (a variance 100 times the rest).
  SignatureWindow window(3, 2);
  window.Add(std::vector<double>{9.0, 1.0}, std::vector<double>{1.0, kNaN});
  window.Add(std::vector<double>{3.0, 4.0}, std::vector<double>{1.0, 1.0});
  window.Add(std::vector<double>{5.0, 6.0}, std::vector<double>{1.0, 2.0});
  window.Add(std::vector<double>{500.0, 5.0}, std::vector<double>{1.0, 3.0});  // first out
  std::vector<double> mean, median;
  window.MeanFloor(mean);
  EXPECT_DOUBLE_EQ(mean[0], 1.0);
  EXPECT_DOUBLE_EQ(mean[1], 2.0);
  window.MedianCorrected(median);
  EXPECT_DOUBLE_EQ(median[0], 4.0);  // of 2, 4, 499
  EXPECT_DOUBLE_EQ(median[1], 3.0);  // of 3, 4, 2
  // corrected-median: the floor is already in the median, only the clamp applies.
  std::vector<double> clamped(2);
  SignatureVariances(RoughnessSignature::kCorrectedMedian, 3.5, median, mean, clamped);
  EXPECT_DOUBLE_EQ(clamped[0], 4.0);
  EXPECT_DOUBLE_EQ(clamped[1], 3.5);
}

// A scale that fewer than half of the frames measured (a profile in short runs: only the
// frames where the line ran unbroken have a window there) is missing from the median
// signature instead of being the median of those few; half or more still counts.
TEST(TemplateDatabaseTest, MedianSignatureLeavesOutAScaleFewFramesMeasured) {
  SignatureWindow window(4, 3);
  window.Add(std::vector<double>{1.0, 2.0, kNaN}, {});
  window.Add(std::vector<double>{2.0, kNaN, kNaN}, {});
  window.Add(std::vector<double>{3.0, 4.0, kNaN}, {});
  window.Add(std::vector<double>{4.0, kNaN, 9.0}, {});
  std::vector<double> median;
  window.MedianCorrected(median);
  EXPECT_DOUBLE_EQ(median[0], 2.5);    // 4 of 4 frames
  EXPECT_DOUBLE_EQ(median[1], 3.0);    // 2 of 4: half, kept (median of 2 and 4)
  EXPECT_TRUE(std::isnan(median[2]));  // 1 of 4: left out
  // Before the window fills, the fraction is of the frames held: 1 of 1.
  SignatureWindow young(4, 1);
  young.Add(std::vector<double>{5.0}, {});
  young.MedianCorrected(median);
  EXPECT_DOUBLE_EQ(median[0], 5.0);
}

}  // namespace
}  // namespace roughscan::core
