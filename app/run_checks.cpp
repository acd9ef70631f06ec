#include "app/run_checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/math.hpp"

namespace roughscan::app {

namespace {

using core::kNaN;  // core/base/math.hpp

// The index of a list element named by `part`: a number ("0"), or for a list per scale a
// scale label ("100mm", app/report.hpp ScaleLabel) looked up in report.scales_m.
bool ListIndex(const Json& report, const Json& list, const std::string& part, std::size_t* index) {
  if (!part.empty() && std::all_of(part.begin(), part.end(), ::isdigit)) {
    *index = std::stoul(part);
    return *index < list.size();
  }
  const auto scales = report.find("scales_m");
  if (scales == report.end() || !scales->is_array() || scales->size() != list.size()) return false;
  for (std::size_t i = 0; i < scales->size(); ++i)
    if ((*scales)[i].is_number() && ScaleLabel((*scales)[i].get<double>()) == part) {
      *index = i;
      return true;
    }
  return false;
}

// The keys of an object, comma-separated (for the note of a missing key).
std::string Keys(const Json& object) {
  std::string out;
  for (auto it = object.begin(); it != object.end(); ++it)
    out += (out.empty() ? "" : ", ") + it.key();
  return out;
}

bool Compare(CheckOp op, double v, double t) {
  switch (op) {
    case CheckOp::kLess:
      return v < t;
    case CheckOp::kLessEqual:
      return v <= t;
    case CheckOp::kGreater:
      return v > t;
    case CheckOp::kGreaterEqual:
      return v >= t;
    case CheckOp::kAbsLessEqual:
      return std::abs(v) <= t;
  }
  return false;
}

std::string OpText(CheckOp op) {
  switch (op) {
    case CheckOp::kLess:
      return "<";
    case CheckOp::kLessEqual:
      return "<=";
    case CheckOp::kGreater:
      return ">";
    case CheckOp::kGreaterEqual:
      return ">=";
    case CheckOp::kAbsLessEqual:
      return "<= (abs)";
  }
  return "?";
}

}  // namespace

// Walks the dotted path one part at a time: an object key, or a list index / scale label.
double MetricValue(const Json& report, const std::string& metric, std::string* note) {
  const Json* at = &report;
  std::string walked;
  std::size_t start = 0;
  while (start <= metric.size()) {
    const std::size_t dot = std::min(metric.find('.', start), metric.size());
    const std::string part = metric.substr(start, dot - start);
    if (at->is_object()) {
      const auto it = at->find(part);
      if (it == at->end()) {
        *note = "'" + part + "' is not in report.json" +
                (walked.empty() ? "" : " under " + walked) + " (keys there: " + Keys(*at) + ")";
        return kNaN;
      }
      at = &*it;
    } else if (at->is_array()) {
      std::size_t index = 0;
      if (!ListIndex(report, *at, part, &index)) {
        *note = "'" + part + "' is not an index of " + walked + " (a list of " +
                std::to_string(at->size()) + ")";
        return kNaN;
      }
      at = &(*at)[index];
    } else {
      *note = walked + " is a single value, it has no '" + part + "'";
      return kNaN;
    }
    walked += (walked.empty() ? "" : ".") + part;
    start = dot + 1;
  }
  if (at->is_boolean()) return at->get<bool>() ? 1.0 : 0.0;
  if (at->is_number()) return at->get<double>();
  *note = at->is_null() ? "no value in this run (null)" : metric + " is not a number";
  return kNaN;
}

std::vector<CheckResult> EvaluateChecks(const std::vector<CheckConfig>& checks,
                                        const Json& report) {
  std::vector<CheckResult> results;
  for (const CheckConfig& c : checks) {
    CheckResult r;
    r.check = c;
    r.value = MetricValue(report, c.metric, &r.note);
    r.passed = std::isfinite(r.value) && Compare(c.op, r.value, c.threshold);
    results.push_back(std::move(r));
  }
  return results;
}

Json ChecksToJson(const std::vector<CheckResult>& results) {
  Json list = Json::array();
  for (const CheckResult& r : results)
    list.push_back({{"metric", r.check.metric},
                    {"op", std::string(core::ChoiceName(r.check.op))},
                    {"threshold", r.check.threshold},
                    {"why", r.check.why},
                    {"value", JsonNumber(r.value)},
                    {"passed", r.passed}});
  return list;
}

void PrintChecks(std::FILE* out, const std::vector<CheckResult>& results) {
  if (!out || results.empty()) return;
  std::fprintf(out, "  checks (the scenario's acceptance criteria):\n");
  for (const CheckResult& r : results) {
    std::string value = r.note;
    if (std::isfinite(r.value)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.4g", r.value);
      value = buf;
    }
    char threshold[64];
    std::snprintf(threshold, sizeof threshold, "%.4g", r.check.threshold);
    std::fprintf(out, "    %s  %s = %s, must be %s %s%s%s\n", r.passed ? "PASS" : "FAIL",
                 r.check.metric.c_str(), value.c_str(), OpText(r.check.op).c_str(), threshold,
                 r.check.why.empty() ? "" : "  -- ", r.check.why.c_str());
  }
}

bool AllPassed(const std::vector<CheckResult>& results) {
  return std::all_of(results.begin(), results.end(), [](const CheckResult& r) { return r.passed; });
}

}  // namespace roughscan::app
