// `roughscan templates build` over a plan of two conditions, through the executable: the
// database records both conditions (one with its own seed) and round-trips, the
// calibration (temperature, unknown threshold) is fitted holding one
// condition out, a class's common offset over its two runs is measured, and bad plans and databases
// exit 2 with one line naming file and key.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "core/classify/template_database.hpp"
#include "tests/app/verb_process.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;

class TemplatesVerbTest : public test::VerbTest {
 protected:
  TemplatesVerbTest() : VerbTest("roughscan_templates_test_") {}
  // A plan over the shipped template base: two classes' worth of frames is set by the
  // caller (--classes); 26 frames give 6 settled signatures per run with K = 20.
  fs::path Plan(const std::string& conditions) const {
    return Write(
        "plan.yaml",
        "base: " + (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "templates.yaml").string() +
            "\nframes: 26\nseeds: [900001]\nconditions:\n" + conditions);
  }
};

TEST_F(TemplatesVerbTest, BuildsOverTwoConditionsAndRecordsThem) {
  const fs::path plan = Plan(
      "  - {name: shade}\n"
      "  - name: sun\n"
      "    seeds: [900007]\n"
      "    set: {lighting.sun.irradiance_w_m2: 300, sensor.laser.power_mw: 50}\n");
  const fs::path out = dir_ / "db.yaml";
  const test::VerbResult r = Run("templates build '" + plan.string() + "' --out '" + out.string() +
                                 "' --classes smooth,gravel --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const core::TemplateDatabase db = core::LoadTemplateDatabase(out);
  EXPECT_EQ(db.version, 2);
  EXPECT_EQ(db.roughness_signature, core::RoughnessSignature::kCorrectedMedian);
  ASSERT_EQ(db.conditions.size(), 2u);
  EXPECT_EQ(db.conditions[0].name, "shade");
  EXPECT_TRUE(db.conditions[0].set.empty());
  EXPECT_EQ(db.conditions[1].name, "sun");
  // The sun condition ran its own seed: recorded, and listed among the database's seeds.
  EXPECT_EQ(db.conditions[1].set,
            (std::vector<std::string>{"lighting.sun.irradiance_w_m2=300",
                                      "sensor.laser.power_mw=50", "seeds=900007"}));
  EXPECT_EQ(db.seeds, (std::vector<std::uint64_t>{900001, 900007}));
  EXPECT_EQ(db.conditions[1].runs, 2);  // two classes x one seed
  ASSERT_EQ(db.templates.size(), 2u);
  // 2 conditions x 6 settled signatures per class.
  EXPECT_EQ(db.templates[0].signatures, 12);
  EXPECT_EQ(db.colour_features, (std::vector<std::string>{"log_rg", "log_bg"}));
  ASSERT_FALSE(db.confidence_temperatures.empty());
  for (const auto& t : db.confidence_temperatures) {
    EXPECT_EQ(t.held_out, "condition");
    EXPECT_EQ(t.signatures, 24);  // every signature held out once
    EXPECT_GT(t.unknown_mean_z2, 0.0);
    // The confidence is the posterior at T (a build fits no logistic model any more).
    EXPECT_TRUE(t.confidence_logistic.empty());
    EXPECT_GT(t.temperature, 0.0);
  }
  // Two runs per class (one per condition): the common offset is measured.
  EXPECT_GT(db.templates[1].ln_variance_common_std, 0.0);
  // Gravel is rougher than smooth at every scale, in either light.
  for (std::size_t k = 0; k < db.scales_m.size(); ++k)
    EXPECT_GT(db.templates[1].ln_variance_mean[k], db.templates[0].ln_variance_mean[k]) << k;
}

TEST_F(TemplatesVerbTest, BadPlansExit2NamingFileAndKey) {
  const fs::path plan = Plan("  - {name: shade, lighting: 3}\n");
  test::VerbResult r =
      Run("templates build '" + plan.string() + "' --out '" + (dir_ / "x.yaml").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(plan.string() + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("key 'conditions[0].lighting' is not a plan key"), std::string::npos)
      << r.err;

  const fs::path dup = Plan("  - {name: a}\n  - {name: a}\n");
  r = Run("templates build '" + dup.string() + "' --out '" + (dir_ / "x.yaml").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("key 'conditions[1].name' repeats the name 'a'"), std::string::npos)
      << r.err;
}

TEST_F(TemplatesVerbTest, TransferRefusesEvalSeedsThatAreBuildSeedsOrNotSeeds) {
  // The shipped transfer plan (its mixed plan builds on 900001-900006): both checks run
  // before anything is rendered.
  const std::string plan =
      (fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "sweeps" / "template_transfer.yaml").string();
  const std::string out = (dir_ / "transfer").string();
  test::VerbResult r =
      Run("templates transfer '" + plan + "' --out '" + out + "' --eval-seeds 800003,900004");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--eval-seeds 800003,900004 holds 900004, a build seed"), std::string::npos)
      << r.err;
  r = Run("templates transfer '" + plan + "' --out '" + out + "' --eval-seeds 8x");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--eval-seeds 8x: must be 'A-B' or 'A,B,...'"), std::string::npos) << r.err;
}

TEST_F(TemplatesVerbTest, ARunRefusesADatabaseWithoutItsConditionsRecord) {
  // A version-2 database whose conditions record was removed: `run` exits 2 naming the
  // database file and the key.
  const fs::path db = Write("db.yaml",
                            "%YAML:1.0\n---\nformat: \"roughscan-surface-templates\"\nversion: 2\n"
                            "scales_m: [0.01]\nrunning_average_frames: 20\ndetrend: ls\n"
                            "extraction: gaussian\nroughness_signature: corrected\n"
                            "roughness_floor_m2: 1e-8\ntemplates:\n"
                            "  - {class: smooth, signatures: 1, ln_variance_mean: [-18.],"
                            " ln_variance_std: [0.1]}\n");
  const fs::path scenario =
      fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "dirt_path_crossing.yaml";
  const test::VerbResult r =
      Run("run '" + scenario.string() + "' --set classification.templates='" + db.string() +
          "' --frames 2 --no-figures --quiet --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(db.string() + ": missing key 'conditions'"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace roughscan::app
