// report.json carries every key docs/design.md §7 fixes (null, never NaN), series.csv its fixed
// columns, and both are replaced atomically.
#include "app/report.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "app/scenario_loader.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

eval::RunScores SomeScores() {
  eval::RunScores s;
  s.scales_m = {0.02, 0.1};
  s.estimated_std_m = {1e-3, kNaN};
  s.ground_true_std_m = {1.25e-3, kNaN};
  s.paired_true_std_m = {1.1e-3, 2e-3};
  s.true_std_m = s.paired_true_std_m;
  s.relative_error = {-0.2, kNaN};
  s.paired_relative_error = {-0.0909, kNaN};
  s.ground_rows = 200;
  s.hidden_fraction = 0.05;
  s.missing_fraction = 0.1;
  s.paired_frames = {9, 0};
  s.height_rmse_m = 4e-4;
  s.detected_fraction = kNaN;
  s.frames = 10;
  s.measured_frames = 9;
  s.no_measurement_frames = 1;
  s.core_ms_median = 0.2;
  s.render_ms_median = std::numeric_limits<double>::infinity();
  return s;
}

TEST(ReportTest, HasEveryFixedKeyAndNoNaN) {
  const Scenario scenario = LoadScenarioFromText("name: demo\nseed: 5\nframes: 10\n", "demo.yaml");
  const Json r = BuildReport(scenario, SomeScores());
  EXPECT_EQ(r["scenario"], "demo");
  EXPECT_EQ(r["seed"], 5u);
  EXPECT_EQ(r["frames"], 10);
  EXPECT_EQ(r["scales_m"].size(), 2u);
  for (const char* pointer :
       {"/roughness/estimated_std_m", "/roughness/true_std_m", "/roughness/ground_true_std_m",
        "/roughness/paired_true_std_m", "/roughness/paired_relative_error",
        "/profile/hidden_fraction", "/profile/missing_fraction", "/profile/height_rmse_m",
        "/profile/detected_fraction", "/timing/core_ms_per_frame_median",
        "/timing/render_ms_per_frame_median", "/measurement/no_measurement_frames",
        "/config/sensor/camera/focal_px", "/config/processing/scales_m"})
    EXPECT_TRUE(r.contains(Json::json_pointer(pointer))) << pointer;
  EXPECT_TRUE(r["roughness"]["estimated_std_m"][1].is_null());
  // The headline error is against the ground truth; the paired one and the alias are kept.
  EXPECT_DOUBLE_EQ(r["roughness"]["relative_error"][0].get<double>(), -0.2);
  EXPECT_DOUBLE_EQ(r["roughness"]["paired_relative_error"][0].get<double>(), -0.0909);
  EXPECT_EQ(r["roughness"]["true_std_m"], r["roughness"]["paired_true_std_m"]);
  EXPECT_TRUE(r["roughness"]["ground_true_std_m"][1].is_null());
  EXPECT_DOUBLE_EQ(r["profile"]["hidden_fraction"].get<double>(), 0.05);
  EXPECT_TRUE(r["profile"]["detected_fraction"].is_null());
  EXPECT_TRUE(r["timing"]["render_ms_per_frame_median"].is_null());
  EXPECT_EQ(r["measurement"]["no_measurement_frames"], 1);
  const std::string text = r.dump();
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_EQ(text.find("inf"), std::string::npos);
  // The config dump round-trips through the loader: it is a valid scenario.
  const Json config = r["config"];
  EXPECT_NO_THROW(LoadScenarioFromText(config.dump(), "config.json"));
}

TEST(ReportTest, SeriesColumns) {
  eval::FrameScore f;
  f.frame = 3;
  f.time_s = 0.3;
  f.distance_m = 0.03;
  f.true_class = "dirt";
  f.has_measurement = true;
  f.est_variance_m2 = {4e-6, kNaN};
  f.avg_variance_m2 = {1e-6, 1e-6};
  f.true_variance_m2 = {kNaN, 9e-6};
  f.true_avg_variance_m2 = {kNaN, kNaN};
  f.ground_variance_m2 = {16e-6, kNaN};
  f.ground_avg_variance_m2 = {25e-6, 36e-6};
  f.rows = {10, 5, 10, 0.0};
  f.noise_floor_variance_m2 = {1e-8, 4e-8};
  f.noise_variance_m2 = 1.21e-8;
  const std::string csv = SeriesCsv({0.0125, 0.1}, {f});
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header,
            "frame,time_s,distance_m,true_class,est_class,"
            "est_std_12.5mm,avg_std_12.5mm,true_std_12.5mm,true_avg_std_12.5mm,"
            "est_std_100mm,avg_std_100mm,true_std_100mm,true_avg_std_100mm,"
            "measured,detected_fraction,motion_px,true_shift_px,class_confidence,"
            "ground_true_std_12.5mm,ground_true_avg_std_12.5mm,"
            "ground_true_std_100mm,ground_true_avg_std_100mm,"
            "noise_floor_std_12.5mm,avg_corrected_std_12.5mm,avg_corrected_ci_low_12.5mm,"
            "avg_corrected_ci_high_12.5mm,avg_std_ci_low_12.5mm,avg_std_ci_high_12.5mm,"
            "noise_floor_std_100mm,avg_corrected_std_100mm,avg_corrected_ci_low_100mm,"
            "avg_corrected_ci_high_100mm,avg_std_ci_low_100mm,avg_std_ci_high_100mm,"
            "height_noise_std_m,height_noise_mad_std_m");
  // An unclassified frame leaves the confidence empty, not NaN; the ground truth's cells
  // follow, then the noise columns (floors as stds; no running-average summary in this
  // frame: empty).
  const std::string ground = ",0.004,0.005,,0.006";
  const std::string noise = ",0.0001,,,,,,0.0002,,,,,,0.00011,\n";
  EXPECT_EQ(csv.substr(csv.find('\n') + 1),
            "3,0.3,0.03,dirt,unknown,0.002,0.001,,,,0.001,0.003,,1,0.5,0,0," + ground + noise);
  f.est_class = "gravel";
  f.class_confidence = 0.75;
  const std::string classified = SeriesCsv({0.0125, 0.1}, {f});
  EXPECT_EQ(classified.substr(classified.find('\n') + 1),
            "3,0.3,0.03,dirt,gravel,0.002,0.001,,,,0.001,0.003,,1,0.5,0,0,0.75" + ground + noise);
}

TEST(ReportTest, FilesAreReplacedAtomically) {
  const fs::path dir = fs::temp_directory_path() / ("roughscan_report_" + std::to_string(getpid()));
  fs::remove_all(dir);
  Json first = {{"run", 1}};
  WriteRunFiles(dir / "out", first, "a\n");
  EXPECT_EQ(ReadAll(dir / "out" / "report.json"), "{\n  \"run\": 1\n}\n");
  // Keep a second name on the old report: an atomic replace leaves its inode untouched.
  fs::create_hard_link(dir / "out" / "report.json", dir / "old.json");
  struct stat before {};
  ASSERT_EQ(::stat((dir / "out" / "report.json").c_str(), &before), 0);
  WriteRunFiles(dir / "out", Json{{"run", 2}}, "b\n");
  struct stat after {};
  ASSERT_EQ(::stat((dir / "out" / "report.json").c_str(), &after), 0);
  EXPECT_NE(before.st_ino, after.st_ino);
  EXPECT_EQ(ReadAll(dir / "old.json"), "{\n  \"run\": 1\n}\n");
  EXPECT_EQ(ReadAll(dir / "out" / "report.json"), "{\n  \"run\": 2\n}\n");
  EXPECT_EQ(ReadAll(dir / "out" / "series.csv"), "b\n");
  // No temporary file is left behind.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "out")) ++entries;
  EXPECT_EQ(entries, 2);
  fs::remove_all(dir);
}

TEST(ReportTest, UnwritableFolderIsAClearError) {
  try {
    WriteRunFiles("/proc/roughscan_cannot_write_here", Json::object(), "");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/roughscan_cannot_write_here"), std::string::npos)
        << e.what();
  }
}

TEST(ReportTest, ScaleLabels) {
  EXPECT_EQ(ScaleLabel(0.1), "100mm");
  EXPECT_EQ(ScaleLabel(0.0125), "12.5mm");
  EXPECT_EQ(ScaleLabel(0.01), "10mm");
}

}  // namespace
}  // namespace roughscan::app
