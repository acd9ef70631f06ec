#include "app/report_sections.hpp"

#include <cstdio>
#include <string>

namespace roughscan::app {

namespace {

std::string Cell(const Json& v, double scale, const char* format) {
  if (!v.is_number()) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, scale * v.get<double>());
  return buf;
}

// "0.68 [0.63, 0.73]" of a scaling_exponent entry; "-" when missing.
std::string ExponentText(const Json& e) {
  if (!e.is_object() || !e["slope"].is_number()) return "-";
  std::string text = Cell(e["slope"], 1.0, "%.3f");
  const Json& ci = e["ci95"];
  if (ci.is_array() && ci.size() == 2 && ci[0].is_number() && ci[1].is_number())
    text += " [" + Cell(ci[0], 1.0, "%.3f") + ", " + Cell(ci[1], 1.0, "%.3f") + "]";
  return text;
}

}  // namespace

SummarySection ProfileParametersSection(const Json& report) {
  SummarySection s;
  if (!report.contains("profile_parameters")) return s;
  s.title = "profile parameters (docs/roughness.md)";
  // The Hurst estimate: measured vs the ground truth vs what the scenario set.
  const Json& e = report["scaling_exponent"];
  std::string line = "scaling exponent (Hurst) " + ExponentText(e["measured"]) + ", true " +
                     ExponentText(e["true"]);
  if (e["scenario_hurst"].is_number())
    line += ", scenario H = " + Cell(e["scenario_hurst"], 1.0, "%.2f");
  s.lines.push_back(line);
  // Measured vs true, one row per parameter.
  const Json& p = report["profile_parameters"];
  const Json& m = p["measured"];
  const Json none = Json::object();
  const Json& t = p["true"].is_object() ? p["true"] : none;
  std::vector<std::string> name, measured, truth;
  const struct {
    const char* key;
    const char* label;
    double scale;
    const char* format;
  } rows[] = {{"ra_m", "Ra (mm)", 1e3, "%.3f"},
              {"rq_m", "Rq (mm)", 1e3, "%.3f"},
              {"rsk", "Rsk", 1.0, "%.2f"},
              {"rku", "Rku", 1.0, "%.2f"},
              {"rz_m", "Rz (mm)", 1e3, "%.3f"},
              {"correlation_length_m", "corr. length (mm)", 1e3, "%.1f"},
              {"psd_slope", "PSD slope", 1.0, "%.2f"},
              {"psd_hurst", "PSD Hurst", 1.0, "%.2f"}};
  for (const auto& r : rows) {
    name.push_back(r.label);
    measured.push_back(Cell(m.value(r.key, Json()), r.scale, r.format));
    truth.push_back(Cell(t.value(r.key, Json()), r.scale, r.format));
  }
  s.table.AddColumn("parameter", name);
  s.table.AddColumn("measured", measured);
  s.table.AddColumn("true", truth);
  return s;
}

std::string StripeFrameHtml(const std::filesystem::path& out_dir, const Json& report) {
  std::error_code ec;
  if (!report.contains("stripe_frame") || !std::filesystem::exists(out_dir / kStripeFrameFile, ec))
    return "";
  const Json& j = report["stripe_frame"];
  char confidence[32] = "-";
  if (j["mean_confidence"].is_number())
    std::snprintf(confidence, sizeof confidence, "%.2f", j["mean_confidence"].get<double>());
  const std::string text =
      "frame " + j.value("frame", Json(0)).dump() + ", the stripe found on " +
      j.value("rows_found", Json(0)).dump() + " rows (mean confidence " + confidence +
      "). Each dot is a row's stripe column, coloured by its confidence; where the truth is "
      "known a cyan tick left of it marks the true column. Look for dots that leave the line "
      "of light (a wrong peak) and rows without a dot (not found).";
  return "<h2>Camera frame</h2>\n<figure><img src='" + std::string(kStripeFrameFile) +
         "' alt='camera frame with the detected stripe'><figcaption><b>" +
         std::string(kStripeFrameFile) + "</b>: " + HtmlEscape(text) + "</figcaption></figure>\n";
}

}  // namespace roughscan::app
