// app/run_checks.hpp: metric paths into report.json (keys, indices, scale labels, booleans),
// the five comparisons, and the verdict lines and JSON, including a metric that is missing.
#include "app/run_checks.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace roughscan::app {
namespace {

Json Report() {
  return Json::parse(R"({"scales_m": [0.02, 0.1],
    "roughness": {"relative_error": [0.07, -0.12]},
    "boundary": {"edge_error_m": [0.0, 0.02], "within_tolerance": true},
    "profile": {"height_rmse_m": null}})");
}

TEST(RunChecksTest, MetricPathsWalkKeysIndicesAndScaleLabels) {
  const Json r = Report();
  std::string note;
  EXPECT_DOUBLE_EQ(MetricValue(r, "roughness.relative_error.100mm", &note), -0.12);
  EXPECT_DOUBLE_EQ(MetricValue(r, "roughness.relative_error.0", &note), 0.07);
  EXPECT_DOUBLE_EQ(MetricValue(r, "boundary.edge_error_m.1", &note), 0.02);
  EXPECT_DOUBLE_EQ(MetricValue(r, "boundary.within_tolerance", &note), 1.0);
  EXPECT_TRUE(std::isnan(MetricValue(r, "boundary.edge_eror_m", &note)));
  EXPECT_EQ(note,
            "'edge_eror_m' is not in report.json under boundary (keys there: edge_error_m, "
            "within_tolerance)");
  EXPECT_TRUE(std::isnan(MetricValue(r, "roughness.relative_error.50mm", &note)));
  EXPECT_EQ(note, "'50mm' is not an index of roughness.relative_error (a list of 2)");
  EXPECT_TRUE(std::isnan(MetricValue(r, "profile.height_rmse_m", &note)));
  EXPECT_EQ(note, "no value in this run (null)");
}

TEST(RunChecksTest, ComparisonsAndVerdicts) {
  const Json r = Report();
  const std::vector<CheckConfig> checks = {
      {"roughness.relative_error.100mm", CheckOp::kAbsLessEqual, 0.10, "10 % check"},
      {"roughness.relative_error.20mm", CheckOp::kAbsLessEqual, 0.10, ""},
      {"boundary.edge_error_m.1", CheckOp::kLess, 0.02, ""},
      {"boundary.edge_error_m.1", CheckOp::kLessEqual, 0.02, ""},
      {"roughness.relative_error.100mm", CheckOp::kGreater, -0.12, ""},
      {"roughness.relative_error.100mm", CheckOp::kGreaterEqual, -0.12, ""},
      {"profile.height_rmse_m", CheckOp::kLessEqual, 1.0, ""},
  };
  const std::vector<CheckResult> results = EvaluateChecks(checks, r);
  ASSERT_EQ(results.size(), checks.size());
  const bool expected[] = {false, true, false, true, false, true, false};
  for (std::size_t i = 0; i < results.size(); ++i) EXPECT_EQ(results[i].passed, expected[i]) << i;
  EXPECT_FALSE(AllPassed(results));
  EXPECT_TRUE(AllPassed({results[1], results[3]}));
  const Json json = ChecksToJson(results);
  EXPECT_EQ(json[0].dump(), R"({"metric":"roughness.relative_error.100mm","op":"abs_le",)"
                            R"("threshold":0.1,"why":"10 % check","value":-0.12,"passed":false})");
  EXPECT_TRUE(json[6]["value"].is_null());
  // The printed lines.
  char* text = nullptr;
  std::size_t size = 0;
  std::FILE* out = open_memstream(&text, &size);
  PrintChecks(out, {results[0], results[1], results[6]});
  std::fclose(out);
  EXPECT_EQ(
      std::string(text, size),
      "  checks (the scenario's acceptance criteria):\n"
      "    FAIL  roughness.relative_error.100mm = -0.12, must be <= (abs) 0.1  -- 10 % check\n"
      "    PASS  roughness.relative_error.20mm = 0.07, must be <= (abs) 0.1\n"
      "    FAIL  profile.height_rmse_m = no value in this run (null), must be <= 1\n");
  std::free(text);
}

}  // namespace
}  // namespace roughscan::app
