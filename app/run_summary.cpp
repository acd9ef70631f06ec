#include "app/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>

#include "app/report_sections.hpp"
#include "app/text_format.hpp"

namespace roughscan::app {

namespace {

bool IsNumber(const Json& v) { return v.is_number(); }

std::string PercentCell(const Json& fraction) {
  return IsNumber(fraction) ? Printf("%.1f %%", 100.0 * fraction.get<double>()) : "-";
}

// "+2.0 cm" from metres.
std::string SignedCentimetreCell(const Json& metres) {
  return IsNumber(metres) ? Printf("%+.1f cm", 100.0 * metres.get<double>()) : "-";
}

std::string MetreCell(const Json& metres) {
  return IsNumber(metres) ? Printf("%.3f m", metres.get<double>()) : "-";
}

// The index of the scale nearest 100 mm (the paper's Fig. 4 scale), in log distance.
std::size_t HeadlineScale(const Json& scales) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < scales.size(); ++i)
    if (std::abs(std::log(scales[i].get<double>() / 0.1)) <
        std::abs(std::log(scales[best].get<double>() / 0.1)))
      best = i;
  return best;
}

// edges: one row per true edge.
SummarySection BoundarySection(const Json& b) {
  SummarySection s;
  s.title = Printf("edges at %.0f mm", 1e3 * b.value("scale_m", 0.0));
  s.lines.push_back(std::string(b.value("within_tolerance", false) ? "within tolerance"
                                                                   : "NOT within tolerance") +
                    ": largest error " + SignedCentimetreCell(b["max_abs_edge_error_m"]) +
                    ", tolerance +-" + Printf("%.1f cm", 100.0 * b.value("tolerance_m", 0.0)));
  std::vector<std::string> truth, located, error;
  const Json& est = b["estimated_edges_m"];
  for (std::size_t i = 0; i < b["true_edges_m"].size(); ++i) {
    truth.push_back(MetreCell(b["true_edges_m"][i]));
    located.push_back(i < est.size() ? MetreCell(est[i]) : "-");
    error.push_back(SignedCentimetreCell(b["edge_error_m"][i]));
  }
  s.table.AddColumn("true edge", truth);
  s.table.AddColumn("located", located);
  s.table.AddColumn("error", error);
  return s;
}

// classification: accuracy, recall per class met, the alternative setting.
SummarySection ClassificationSection(const Json& c) {
  SummarySection s;
  s.title = "classification";
  std::string line =
      Printf("%s of %d settled frames (%s%s)", PercentCell(c["accuracy"]).c_str(),
             c.value("frames_scored", 0), c.value("distance", std::string("?")).c_str(),
             c.value("colour", false) ? ", roughness + colour" : ", roughness");
  if (c.contains("alternative"))
    line += "; " + std::string(c["alternative"].value("colour", false) ? "with" : "without") +
            " colour " + PercentCell(c["alternative"]["accuracy"]);
  s.lines.push_back(line);
  std::vector<std::string> names, recall;
  for (auto it = c["recall"].begin(); it != c["recall"].end(); ++it)
    if (IsNumber(*it)) {
      names.push_back(it.key());
      recall.push_back(PercentCell(*it));
    }
  s.table.AddColumn("class met", names);
  s.table.AddColumn("recall", recall);
  return s;
}

// survey: one row per surface class.
SummarySection SurveySection(const Json& sv) {
  SummarySection s;
  s.title = "surface survey (per surface, run averages)";
  const Json& scales = sv["scales_m"];
  if (scales.empty()) return s;
  const std::size_t head = HeadlineScale(scales);
  const std::vector<std::size_t> shown = {0, head, scales.size() - 1};
  std::vector<std::string> names, frames;
  for (std::size_t i = 0; i < sv["classes"].size(); ++i) {
    names.push_back(sv["classes"][i].get<std::string>());
    frames.push_back(std::to_string(sv["frames"][i].get<long long>()));
  }
  s.table.AddColumn("surface", names);
  s.table.AddColumn("frames", frames);
  for (std::size_t k = 0; k < shown.size(); ++k) {
    if (k > 0 && shown[k] == shown[k - 1]) continue;
    const std::size_t j = shown[k];
    std::vector<std::string> cells;
    for (std::size_t i = 0; i < names.size(); ++i)
      cells.push_back(MillimetreCell(sv["estimated_std_m"][i][j]) + " / " +
                      MillimetreCell(sv["true_std_m"][i][j]));
    s.table.AddColumn(Printf("std %.0f mm, measured / true", 1e3 * scales[j].get<double>()), cells);
  }
  std::vector<std::string> errors;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Json &e = sv["estimated_std_m"][i][head], &tr = sv["true_std_m"][i][head];
    errors.push_back(IsNumber(e) && IsNumber(tr) && tr.get<double>() > 0
                         ? SignedPercentCell(e.get<double>() / tr.get<double>() - 1.0)
                         : "-");
  }
  s.table.AddColumn(Printf("error %.0f mm", 1e3 * scales[head].get<double>()), errors);
  return s;
}

// navigation: the path scores and the traversability accuracy.
SummarySection NavigationSection(const Json& report) {
  const Json& n = report["navigation"];
  SummarySection s;
  s.title = "navigation";
  // A run that never stood on the path has no cross-track error (null): "-", not 0.
  const auto field = [&](const char* key) { return n.contains(key) ? n[key] : Json(); };
  s.lines.push_back(
      Printf("followed %s of the path (driven %s), on path %s, cross-track %s mean, %s max; "
             "%d surveys; stopped by %s",
             MetreCell(field("distance_followed_m")).c_str(), MetreCell(field("driven_m")).c_str(),
             PercentCell(field("on_path_fraction")).c_str(),
             MetreCell(field("cross_track_error_mean_m")).c_str(),
             MetreCell(field("cross_track_error_max_m")).c_str(),
             field("surveys").is_number_integer() ? field("surveys").get<int>() : 0,
             field("stop").is_string() ? field("stop").get<std::string>().c_str() : "?"));
  if (report.contains("survey") && report["survey"].contains("traversable_pixel_accuracy")) {
    const Json& sv = report["survey"];
    std::vector<std::string> who = {"CSC (the paper)"},
                             acc = {PercentCell(sv["traversable_pixel_accuracy"])},
                             trav = {PercentCell(sv["traversable_recall"])},
                             untrav = {PercentCell(sv["untraversable_recall"])};
    if (sv.contains("baseline_traversable_pixel_accuracy")) {
      who.push_back("graph baseline");
      acc.push_back(PercentCell(sv["baseline_traversable_pixel_accuracy"]));
      trav.push_back(PercentCell(sv["baseline_traversable_recall"]));
      untrav.push_back(PercentCell(sv["baseline_untraversable_recall"]));
    }
    s.table.AddColumn("segmenter", who);
    s.table.AddColumn("traversable pixel accuracy", acc);
    s.table.AddColumn("recall traversable", trav);
    s.table.AddColumn("recall untraversable", untrav);
  }
  return s;
}
}  // namespace

void TextTable::AddColumn(std::string header, std::vector<std::string> cells) {
  headers_.push_back(std::move(header));
  columns_.push_back(std::move(cells));
}

std::string TextTable::Render(const std::string& indent) const {
  std::size_t rows = 0;
  std::vector<std::size_t> width(headers_.size());
  for (std::size_t c = 0; c < headers_.size(); ++c) {
    rows = std::max(rows, columns_[c].size());
    width[c] = headers_[c].size();
    for (const std::string& cell : columns_[c]) width[c] = std::max(width[c], cell.size());
  }
  std::string out;
  for (std::size_t r = 0; r <= rows; ++r) {
    std::string line = indent;
    for (std::size_t c = 0; c < headers_.size(); ++c) {
      const std::string& cell =
          r == 0 ? headers_[c] : (r - 1 < columns_[c].size() ? columns_[c][r - 1] : "");
      line += (c ? "  " : "") + std::string(width[c] - cell.size(), ' ') + cell;
    }
    out += line + "\n";
  }
  return out;
}

std::string MillimetreCell(const Json& metres) {
  return IsNumber(metres) ? Printf("%.3f mm", 1e3 * metres.get<double>()) : "-";
}

std::string SignedPercentCell(const Json& fraction) {
  return IsNumber(fraction) ? Printf("%+.1f %%", 100.0 * fraction.get<double>()) : "-";
}

std::string HtmlEscape(const std::string& text) {
  std::string out;
  for (char ch : text) switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '\'':
        out += "&#39;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  return out;
}

std::string TextTable::RenderHtml() const {
  std::size_t rows = 0;
  for (const auto& c : columns_) rows = std::max(rows, c.size());
  std::string out = "<table><tr>";
  for (const std::string& h : headers_) out += "<th>" + HtmlEscape(h) + "</th>";
  out += "</tr>\n";
  for (std::size_t r = 0; r < rows; ++r) {
    out += "<tr>";
    for (const auto& c : columns_) out += "<td>" + HtmlEscape(r < c.size() ? c[r] : "") + "</td>";
    out += "</tr>\n";
  }
  return out + "</table>\n";
}

std::vector<SummarySection> HeadlineSections(const Json& report) {
  std::vector<SummarySection> out;
  if (report.contains("navigation")) out.push_back(NavigationSection(report));
  if (report.contains("boundary")) out.push_back(BoundarySection(report["boundary"]));
  if (report.contains("classification"))
    out.push_back(ClassificationSection(report["classification"]));
  if (report.contains("survey") && report["survey"].contains("classes"))
    out.push_back(SurveySection(report["survey"]));
  if (report.contains("stages") && report["stages"].contains("frame")) {
    SummarySection s;
    s.title = "stripe stages";
    s.lines.push_back("frame " + report["stages"]["frame"].dump() +
                      " kept in stages/ (figures/stripe_stages.png when figures are made)");
    out.push_back(s);
  }
  return out;
}

SummarySection RoughnessSection(const Json& report, bool after_headlines) {
  SummarySection s;
  s.title = after_headlines ? "roughness of the whole run (every surface met, averaged together)"
                            : "roughness (run averages)";
  const Json& r = report["roughness"];
  // The estimate with its 95 % interval, the ground truth (under the whole stripe) and the
  // paired truth (at the measured positions), and the error against the ground.
  std::vector<std::string> scale, est, ci, ground, paired, err;
  const auto at = [&r](const char* key, std::size_t i) {
    return r.contains(key) && i < r[key].size() ? r[key][i] : Json();
  };
  for (std::size_t i = 0; i < report["scales_m"].size(); ++i) {
    scale.push_back(Printf("%.0f mm", 1e3 * report["scales_m"][i].get<double>()));
    est.push_back(MillimetreCell(r["estimated_std_m"][i]));
    const Json interval = at("std_ci95_m", i);
    ci.push_back(
        interval.is_array() && interval.size() == 2 && IsNumber(interval[0]) &&
                IsNumber(interval[1])
            ? Printf("%.3f-%.3f", 1e3 * interval[0].get<double>(), 1e3 * interval[1].get<double>())
            : std::string("-"));
    ground.push_back(MillimetreCell(at("ground_true_std_m", i)));
    paired.push_back(MillimetreCell(at("paired_true_std_m", i)));
    err.push_back(SignedPercentCell(r["relative_error"][i]));
  }
  s.table.AddColumn("scale", scale);
  s.table.AddColumn("est std", est);
  s.table.AddColumn("95 % interval (mm)", ci);
  s.table.AddColumn("ground std", ground);
  s.table.AddColumn("paired std", paired);
  s.table.AddColumn("error vs ground", err);
  const Json& p = report["profile"];
  if (p.value("visible_rows", 0LL) > 0)
    s.lines.push_back("height RMSE " + MillimetreCell(p["height_rmse_m"]) + ", stripe found on " +
                      PercentCell(p["detected_fraction"]) + " of visible rows" +
                      (p.contains("hidden_fraction") ? ", " + PercentCell(p["hidden_fraction"]) +
                                                           " of the stripe hidden from the camera"
                                                     : std::string()));
  // The occlusion correction, when on (core/measure/occlusion_correction.hpp).
  if (r.contains("occlusion_factor") && IsNumber(r["occlusion_factor"]) &&
      r["occlusion_factor"].get<double>() != 1.0)
    s.lines.push_back(Printf("est std includes the occlusion factor x%.3f (",
                             r["occlusion_factor"].get<double>()) +
                      PercentCell(r["occlusion_missing_fraction"]) +
                      " of the profiles' rows without a height, processing.occlusion_gain " +
                      Printf("%g)", r.value("occlusion_gain", 0.0)));
  return s;
}

std::string SectionText(const SummarySection& section) {
  std::string text = "  " + section.title + ":";
  for (std::size_t i = 0; i < section.lines.size(); ++i)
    text += (i == 0 ? " " : "\n    ") + section.lines[i];
  text += "\n";
  if (!section.table.empty()) text += section.table.Render("    ");
  return text;
}

void PrintRunSummary(std::FILE* out, const Json& report, const std::filesystem::path& report_path,
                     const std::string& figures_note) {
  const Json& m = report["measurement"];
  std::fprintf(out, "roughscan run: %s, seed %s, backend %s: %s frames (%s measured)\n",
               report["scenario"].get<std::string>().c_str(), report["seed"].dump().c_str(),
               report["backend"].get<std::string>().c_str(), report["frames"].dump().c_str(),
               m["measured_frames"].dump().c_str());
  const std::vector<SummarySection> headlines = HeadlineSections(report);
  for (const SummarySection& s : headlines) std::fputs(SectionText(s).c_str(), out);
  std::fputs(SectionText(RoughnessSection(report, !headlines.empty())).c_str(), out);
  if (const SummarySection p = ProfileParametersSection(report); !p.title.empty())
    std::fputs(SectionText(p).c_str(), out);
  const Json& t = report["timing"];
  const auto ms = [](const Json& v, const char* format) {
    return IsNumber(v) ? Printf(format, v.get<double>()) : std::string("-");
  };
  std::fprintf(out, "  timing (median per frame): core %s ms, render %s ms\n",
               ms(t["core_ms_per_frame_median"], "%.3f").c_str(),
               ms(t["render_ms_per_frame_median"], "%.2f").c_str());
  std::fprintf(out, "  report: %s (series.csv and report.html beside it)\n",
               report_path.string().c_str());
  std::fprintf(out, "  figures: %s\n", figures_note.c_str());
}

}  // namespace roughscan::app
