// The `checks:` list of a scenario (issue 20): the scenario's own acceptance criteria, each
// a metric of report.json compared with a threshold. The run evaluates them after the
// report is built (app/run_checks.hpp), prints one PASS/FAIL line each, writes them to
// report.json as `checks`, and `roughscan run --check` exits 1 when one fails.
//
//   checks:
//     - {metric: boundary.max_abs_edge_error_m, op: le, threshold: 0.05,
//        why: "path edges within +-5 cm"}
//
// `metric` is a dotted path into report.json: object keys, list indices (`.0`), and for a
// list per scale (roughness.*) the scale's label (`roughness.relative_error.100mm`). A
// boolean counts as 1 (true) or 0 (false).
#pragma once

#include <string>

#include "core/base/choice.hpp"
#include "core/base/config_schema.hpp"

namespace roughscan::app {

// How the metric's value v is compared with the threshold t.
enum class CheckOp { kLess, kLessEqual, kGreater, kGreaterEqual, kAbsLessEqual };
inline constexpr core::ChoiceTable<CheckOp, 5> kCheckOpNames{{{CheckOp::kLess, "lt"},
                                                              {CheckOp::kLessEqual, "le"},
                                                              {CheckOp::kGreater, "gt"},
                                                              {CheckOp::kGreaterEqual, "ge"},
                                                              {CheckOp::kAbsLessEqual, "abs_le"}}};
constexpr const auto& ChoiceNames(CheckOp) { return kCheckOpNames; }

struct CheckConfig {
  std::string metric;
  CheckOp op{CheckOp::kLessEqual};
  double threshold{0.0};
  std::string why;  // the criterion in words, printed beside the verdict

  template <class V>
  void VisitFields(V& v) {
    v.Field("metric", metric,
            {.doc = "dotted path into report.json (keys, list indices, or a scale label such as "
                    "roughness.relative_error.100mm)"});
    v.Field("op", op,
            {.doc = "comparison of the value v with the threshold t: v < t, v <= t, v > t, "
                    "v >= t, |v| <= t"});
    v.Field("threshold", threshold, {.doc = "the threshold t", .min = -1e12, .max = 1e12});
    v.Field("why", why, {.doc = "the criterion in words (printed beside PASS/FAIL)"});
  }

  void Validate() const {
    if (metric.empty())
      throw core::ConfigError("metric",
                              "must name a report.json value, e.g. 'profile.detected_fraction'");
  }
};

}  // namespace roughscan::app
