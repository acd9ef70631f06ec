// Evaluates a scenario's `checks:` (app/check_config.hpp) against its report.json: one
// verdict per check, printed as PASS/FAIL lines and written to the report as
//   checks: [{metric, op, threshold, why, value, passed}, ...]
// A metric that is not in the report, or is null there, fails (value null) and the line
// says so.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "app/check_config.hpp"
#include "app/report.hpp"

namespace roughscan::app {

struct CheckResult {
  CheckConfig check;
  double value = 0.0;  // NaN when the metric is missing or null
  bool passed = false;
  std::string note;  // why there is no value ("" when there is one)
};

// The value at a dotted path of `report` (app/check_config.hpp); NaN and a note when the
// path does not lead to a number or a boolean.
double MetricValue(const Json& report, const std::string& metric, std::string* note);

std::vector<CheckResult> EvaluateChecks(const std::vector<CheckConfig>& checks, const Json& report);

Json ChecksToJson(const std::vector<CheckResult>& results);

// "  PASS  boundary.max_abs_edge_error_m = 0.02 <= 0.05  (path edges within +-5 cm)"
void PrintChecks(std::FILE* out, const std::vector<CheckResult>& results);

bool AllPassed(const std::vector<CheckResult>& results);

}  // namespace roughscan::app
