#include "app/report_html.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <vector>

#include "app/report_sections.hpp"
#include "app/run_summary.hpp"
#include "app/sweep_store.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;

// The scenario keys a reader needs to place the run (dotted paths into report.config).
constexpr const char* kKeySettings[] = {
    "backend",
    "frames",
    "terrain.base.type",
    "terrain.size_m",
    "sensor.laser.power_mw",
    "sensor.laser.stripes",
    "sensor.camera.bandpass_nm",
    "sensor.camera.fps",
    "lighting.sun.irradiance_w_m2",
    "platform.speed_m_s",
    "processing.stripe_signal",
    "processing.extraction",
    "processing.detrend",
    "processing.running_average_frames",
    "navigation.enabled",
};

// The value at a dotted path of `config`, as text ("" when missing).
std::string ConfigText(const Json& config, const std::string& dotted) {
  const Json* at = &config;
  std::size_t start = 0;
  while (start <= dotted.size()) {
    const std::size_t dot = std::min(dotted.find('.', start), dotted.size());
    const auto it = at->find(dotted.substr(start, dot - start));
    if (!at->is_object() || it == at->end()) return "";
    at = &*it;
    start = dot + 1;
  }
  return at->is_string() ? at->get<std::string>() : at->dump();
}

// The captions: what each figure shows and what to look for.
const std::map<std::string, std::string>& Captions() {
  static const std::map<std::string, std::string> captions = {
      {"multiscale_std.png",
       "Run-averaged std of the detrended height against window width, measured (red) and "
       "true (black), log-log. The curves should lie on each other; a gap that opens toward "
       "small windows is stripe noise, a constant ratio a scale (calibration) error."},
      {"std_100mm_vs_distance.png",
       "The running-average std at the 100 mm window along the run, measured and true. After "
       "the first K frames the measured curve should follow the true one; a drift or a jump "
       "marks ground the stripe did not see well."},
      {"edge_crossing.png",
       "The paper's Fig. 4: std at the edge scale along the run with the true path edges (grey "
       "bands) and the located edges (dashed). The dashed lines should fall inside the bands "
       "(the tolerance)."},
      {"surface_survey.png",
       "The paper's Fig. 3: multiscale std per surface, measured (solid) and true (dashed). "
       "Curves of different surfaces should separate, and each measured curve should lie on "
       "its true one."},
      {"stripe_stages.png",
       "The paper's Fig. 2 on one frame: the captured image with the stripe window, the "
       "differenced plane, the extracted profile and the detrended profile beside the truth. "
       "The stripe should stand out in the difference and the profile should follow the truth."},
      {"confusion.png",
       "Confusion matrix of the settled frames (true class in rows). Mass off the diagonal "
       "shows which surfaces the classifier mixes up."},
      {"navigation_mosaic.png",
       "The last survey's mosaic (laser off, pan/tilt sweep) with the trajectory the robot then "
       "drove (red). The red line should stay on the path."},
      {"navigation_segmentation.png",
       "The survey's segmentation: CSC (left, the paper) and the graph baseline (right), with "
       "the measured rectangle (yellow) and the chosen patch (cyan). The chosen patch should "
       "lie on the smooth ground ahead."},
      {"navigation_topview.png",
       "Top view in metres: the true classes (top) and the traversability map the robot built "
       "(bottom), with the trajectory (red). The map should be white (traversable) where the "
       "path is and the trajectory should stay on the path."},
  };
  return captions;
}

// A number in 4 significant digits ("0.02", "-0.1234").
std::string Number4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The verdicts: checks, then warnings.
std::string VerdictsHtml(const Json& report) {
  std::string out = "<h2>Verdicts</h2>\n";
  const Json& checks = report["checks"];
  if (checks.empty()) {
    out +=
        "<p>This scenario states no acceptance checks (a <code>checks:</code> list, "
        "docs/scenarios.md).</p>\n";
  } else {
    out +=
        "<table><tr><th>verdict</th><th>metric</th><th>value</th><th>criterion</th>"
        "<th>why</th></tr>\n";
    for (const Json& c : checks) {
      const bool pass = c.value("passed", false);
      out += std::string("<tr><td class='") + (pass ? "pass'>PASS" : "fail'>FAIL") + "</td><td>" +
             HtmlEscape(c["metric"].get<std::string>()) + "</td><td>" +
             (c["value"].is_number() ? Number4(c["value"].get<double>()) : "none") + "</td><td>" +
             HtmlEscape(c["op"].get<std::string>() + " " + Number4(c["threshold"].get<double>())) +
             "</td><td>" + HtmlEscape(c.value("why", "")) + "</td></tr>\n";
    }
    out += "</table>\n";
  }
  const Json& warnings = report["warnings"];
  if (warnings.empty()) {
    out +=
        "<p>No warnings: the run's own health checks (frames measured, stripe found, "
        "terrain, motion search, clipping) found nothing.</p>\n";
  } else {
    out += "<ul class='warnings'>\n";
    for (const Json& w : warnings)
      out += "<li><b>warning [" + HtmlEscape(w["code"].get<std::string>()) +
             "]</b>: " + HtmlEscape(w["message"].get<std::string>()) + "</li>\n";
    out += "</ul>\n";
  }
  return out;
}

std::string SectionHtml(const SummarySection& s) {
  std::string out = "<h2>" + HtmlEscape(s.title) + "</h2>\n";
  for (const std::string& line : s.lines) out += "<p>" + HtmlEscape(line) + "</p>\n";
  if (!s.table.empty()) out += s.table.RenderHtml();
  return out;
}

// Every PNG in out_dir/figures with its caption; a sentence when there are none.
std::string FiguresHtml(const fs::path& out_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out_dir / "figures", ec))
    if (entry.path().extension() == ".png") names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  if (names.empty())
    return "<h2>Figures</h2>\n<p>No figures in this run (--no-figures, or python3-matplotlib "
           "missing: the summary's \"figures:\" line says which).</p>\n";
  std::string out = "<h2>Figures</h2>\n";
  for (const std::string& n : names) {
    const std::string caption = FigureCaption(n);
    out += "<figure><img src='figures/" + HtmlEscape(n) + "' alt='" + HtmlEscape(n) +
           "'><figcaption><b>" + HtmlEscape(n) + "</b>" +
           (caption.empty() ? "" : ": " + HtmlEscape(caption)) + "</figcaption></figure>\n";
  }
  return out;
}

}  // namespace

std::string ScenarioDescription(const fs::path& scenario_file) {
  std::ifstream in(scenario_file);
  std::string line, text;
  while (std::getline(in, line) && !line.empty() && line[0] == '#') {
    std::string body = line.substr(line.size() > 1 && line[1] == ' ' ? 2 : 1);
    if (body.empty())
      text += "\n\n";
    else
      text += (text.empty() || text.back() == '\n' ? "" : " ") + body;
  }
  return text;
}

std::string FigureCaption(const std::string& file_name) {
  const auto it = Captions().find(file_name);
  return it == Captions().end() ? "" : it->second;
}

std::string ReportHtml(const fs::path& out_dir, const Json& report, const Scenario& scenario) {
  std::string h =
      "<!doctype html>\n<html><head><meta charset='utf-8'><title>" +
      HtmlEscape(report["scenario"].get<std::string>()) +
      " - roughscan report</title>\n<style>body{font-family:sans-serif;max-width:1000px;"
      "margin:auto;padding:0 1em}table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px "
      "solid #bbb;padding:2px 8px;text-align:right}th{background:#eee}td.pass{color:#060;"
      "font-weight:bold}td.fail{color:#b00;font-weight:bold}ul.warnings li{color:#840}"
      "img{max-width:100%}figcaption{font-size:90%;margin-bottom:1.5em}</style></head><body>\n";
  h += "<h1>" + HtmlEscape(report["scenario"].get<std::string>()) + "</h1>\n";
  h += "<p>seed " + report["seed"].dump() + ", " + report["frames"].dump() + " of " +
       report["frames_requested"].dump() + " frames, backend " +
       HtmlEscape(report["backend"].get<std::string>()) + ", roughscan " +
       HtmlEscape(report["roughscan_version"].get<std::string>()) +
       ". Data: <a href='report.json'>"
       "report.json</a>, <a href='series.csv'>series.csv</a> (one row per frame).</p>\n";
  // The description: the scenario file's leading comment, paragraph by paragraph.
  const std::string description = ScenarioDescription(scenario.source.file);
  std::size_t start = 0;
  while (start < description.size()) {
    const std::size_t end = std::min(description.find("\n\n", start), description.size());
    if (end > start)
      h +=
          "<p class='description'>" + HtmlEscape(description.substr(start, end - start)) + "</p>\n";
    start = end + 2;
  }
  h += "<h2>Key settings</h2>\n<table>";
  for (const char* key : kKeySettings) {
    const std::string value = ConfigText(report["config"], key);
    if (!value.empty())
      h += "<tr><th>" + HtmlEscape(key) + "</th><td>" + HtmlEscape(value) + "</td></tr>";
  }
  h += "</table>\n<p>Every key as run: <code>config</code> in report.json.</p>\n";
  h += VerdictsHtml(report);
  const std::vector<SummarySection> headlines = HeadlineSections(report);
  for (const SummarySection& s : headlines) h += SectionHtml(s);
  h += SectionHtml(RoughnessSection(report, !headlines.empty()));
  h += "<p>error = measured / true - 1, signed: + is a measured std above the truth.</p>\n";
  if (const SummarySection p = ProfileParametersSection(report); !p.title.empty())
    h += SectionHtml(p);
  h += StripeFrameHtml(out_dir, report);
  h += FiguresHtml(out_dir);
  return h + "</body></html>\n";
}

void WriteReportHtml(const fs::path& out_dir, const Json& report, const Scenario& scenario) {
  WriteFileAtomic(out_dir / "report.html", ReportHtml(out_dir, report, scenario));
}

}  // namespace roughscan::app
