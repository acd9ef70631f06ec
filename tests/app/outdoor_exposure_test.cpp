// Issue 24 end to end through `roughscan run`: in sun, behind the filter, with no exposure
// key set, more laser power never measures worse (beyond noise), and a laser too weak for
// the sun gives one warning with the numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/app/verb_process.hpp"

namespace {

namespace fs = std::filesystem;
using roughscan::app::test::ReadAll;

class OutdoorExposureTest : public roughscan::app::test::VerbTest {
 protected:
  OutdoorExposureTest() : VerbTest("roughscan_outdoor_") {}

  // The quickstart head on a small terrain in sun; returns report.json.
  nlohmann::json RunInSun(const std::string& out, const std::string& extra,
                          const std::string& flags = "--no-figures --quiet") {
    const auto r =
        Run("run '" + (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "quickstart.yaml").string() +
            "' --out '" + (dir_ / out).string() + "' --frames 12 --seed 31 " + flags +
            " --set 'terrain.size_m=[1.0, 0.6]' --set lighting.sun.elevation_deg=60 " + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    last_out_ = r.out + r.err;
    return nlohmann::json::parse(ReadAll(dir_ / out / "report.json"));
  }
  std::string last_out_;
};

TEST_F(OutdoorExposureTest, MoreLaserPowerNeverMeasuresWorseBeyondNoise) {
  // 20, 60 and 200 mW in 600 W/m^2 behind a 10 nm filter: rows found may drop by at most
  // 2 points, the height RMSE grow by at most 15 % and the std's error at a scale >= 20 mm
  // by at most 3 points from one power to the next (all against the simulator's truth; at
  // f8b1289: rows 99.85 / 100 / 100 %, RMSE 0.132 / 0.124 / 0.117 mm, largest |error| at
  // 20-180 mm 2.7 / 3.7 / 3.3 %).
  double rows = 0.0, rmse = 1e9;
  std::vector<double> error_bound(8, 0.1);
  for (const char* power : {"20", "60", "200"}) {
    SCOPED_TRACE(power);
    const nlohmann::json r = RunInSun(std::string("p") + power,
                                      "--set lighting.sun.irradiance_w_m2=600 --set "
                                      "sensor.camera.bandpass_nm=10 --set sensor.laser.power_mw=" +
                                          std::string(power));
    const double found = r["profile"]["detected_fraction"].get<double>();
    const double height_rmse_m = r["profile"]["height_rmse_m"].get<double>();
    EXPECT_GE(found, rows - 0.02);
    EXPECT_LE(height_rmse_m, 1.15 * rmse);
    EXPECT_GE(found, 0.9);
    EXPECT_TRUE(r["exposure"]["warning"].is_null());
    const auto& scales = r["scales_m"];
    const auto& error = r["roughness"]["relative_error"];
    ASSERT_EQ(scales.size(), error_bound.size());
    for (std::size_t k = 0; k < scales.size(); ++k) {
      if (scales[k].get<double>() < 0.02 - 1e-9) continue;
      const double e = std::abs(error[k].get<double>());
      EXPECT_LE(e, error_bound[k]) << "scale " << scales[k].get<double>();
      error_bound[k] = std::min(error_bound[k], e + 0.03);
    }
    rows = std::max(rows, found);
    rmse = std::min(rmse, height_rmse_m);
  }
}

TEST_F(OutdoorExposureTest, RowsWhereTheLineIsHiddenLeaveNoStrayCentreOnRoughPaperInShade) {
  // scenarios/sweeps/outdoor_defaults.yaml's set-up, rough paper without sun, 30 mW behind
  // the filter, development seed 12, 13 frames: frames 9 and 12 have runs of rows where
  // the line is hidden, and the extractor's pick on them (confidence 1 on the black plane)
  // landed 10-60 mm off the ground: height RMSE 1.12 mm, std +337 % at 20 mm before
  // core/measure/stray_rows.hpp; 0.085 mm and within 5 % after.
  const auto r =
      Run("run '" + (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "quickstart.yaml").string() +
          "' --out '" + (dir_ / "paper").string() +
          "' --frames 13 --seed 12 --no-figures --quiet --set platform.follow_terrain=false "
          "--set sensor.camera.bandpass_nm=10 --set lighting.sun.elevation_deg=60 "
          "--set lighting.sun.irradiance_w_m2=0 "
          "--set sensor.laser.power_mw=30 --set terrain.base.type=rough_paper");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(ReadAll(dir_ / "paper" / "report.json"));
  EXPECT_LT(report["profile"]["height_rmse_m"].get<double>(), 0.0002);
  EXPECT_GE(report["profile"]["detected_fraction"].get<double>(), 0.95);
  const auto& scales = report["scales_m"];
  const auto& error = report["roughness"]["relative_error"];
  for (std::size_t k = 0; k < scales.size(); ++k)
    if (scales[k].get<double>() >= 0.02 - 1e-9) {
      SCOPED_TRACE(scales[k].get<double>());
      EXPECT_LE(std::abs(error[k].get<double>()), 0.1);
    }
}

TEST_F(OutdoorExposureTest, OutdoorProcessingKeepsTheDimRowsOfSunlitGravel) {
  // scenarios/outdoor.yaml on gravel in full sun with 30 mW behind the filter, development
  // seed 12, 15 frames. On a stone's steep or dark faces the stripe stands about 30 DN above
  // the background, against a residual of the sunlit stones in the frame difference of about
  // 20 DN, so those rows read confidence 0.3-0.6 with their centre on the line (simulator
  // truth, docs/design.md §6). outdoor.yaml keeps rows down to 0.3 (the stray-row rule drops
  // the occluded picks that quickstart's 0.6 was set against). Measured at 4d9e420: rows
  // 93.4 % at 0.3 against 80.1 % at 0.6, largest |error| at 20-180 mm 3.9 % against 11.8 %,
  // height RMSE 0.29 / 0.17 mm.
  auto run = [&](const std::string& out, const std::string& extra) {
    const auto r =
        Run("run '" + (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "outdoor.yaml").string() +
            "' --out '" + (dir_ / out).string() +
            "' --frames 15 --seed 12 --no-figures --quiet --set 'terrain.size_m=[1.0, 0.6]' "
            "--set terrain.base.type=gravel --set lighting.sun.irradiance_w_m2=1000 "
            "--set sensor.laser.power_mw=30 " +
            extra);
    EXPECT_EQ(r.code, 0) << r.err;
    return nlohmann::json::parse(ReadAll(dir_ / out / "report.json"));
  };
  const nlohmann::json kept = run("outdoor", "");
  const nlohmann::json strict = run("strict", "--set processing.weak_row_confidence=0.6");
  const double rows = kept["profile"]["detected_fraction"].get<double>();
  EXPECT_GE(rows, 0.9);
  EXPECT_GE(rows, strict["profile"]["detected_fraction"].get<double>() + 0.08);
  // The rows let in are on the line: heights within 0.5 mm RMS of the truth, and every
  // scale from 20 mm within 10 % of the true ground.
  EXPECT_LT(kept["profile"]["height_rmse_m"].get<double>(), 0.0005);
  const auto& scales = kept["scales_m"];
  const auto& error = kept["roughness"]["relative_error"];
  for (std::size_t k = 0; k < scales.size(); ++k)
    if (scales[k].get<double>() >= 0.02 - 1e-9) {
      SCOPED_TRACE(scales[k].get<double>());
      EXPECT_LE(std::abs(error[k].get<double>()), 0.1);
    }
}

TEST_F(OutdoorExposureTest, ALaserTooWeakForTheSunGivesOneWarningWithTheNumbers) {
  // The paper's 1 mW stripe in full sun without a filter: found on (almost) no row.
  const nlohmann::json r =
      RunInSun("weak", "--set lighting.sun.irradiance_w_m2=1000", "--no-figures");
  const std::string warning = r["exposure"]["warning"].get<std::string>();
  EXPECT_EQ(warning.rfind("stripe not visible: found on ", 0), 0u) << warning;
  EXPECT_NE(warning.find("laser 1 mW at full power, sun 1000 W/m2, no filter; the laser-power "
                         "study (docs/studies.md) gives"),
            std::string::npos)
      << warning;
  // Said once, as one line: the run's health check (app/run_health.hpp) already names the
  // stripe that was not found, with the study's fix, so the exposure diagnosis (with its
  // numbers in report.json) is not printed a second time.
  const std::string line = "roughscan: warning [stripe_not_found]: ";
  const auto at = last_out_.find(line);
  ASSERT_NE(at, std::string::npos) << last_out_;
  EXPECT_EQ(last_out_.find(line, at + 1), std::string::npos) << last_out_;
  EXPECT_EQ(last_out_.find("stripe not visible"), std::string::npos) << last_out_;
  EXPECT_EQ(r["warnings"][0]["code"], "stripe_not_found") << r["warnings"].dump();
}

}  // namespace
