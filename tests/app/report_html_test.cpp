// app/report_html.hpp and app/run_summary.hpp: report.html's parts from a report written
// by hand (the verdicts, the warnings, the signed errors, the links, the figures sentence
// without figures, the scenario's description from its comment), the captions, and the
// terminal tables with signed numbers in plain notation.
#include "app/report_html.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/report_sections.hpp"
#include "app/run_summary.hpp"

namespace roughscan::app {
namespace {

namespace fs = std::filesystem;

Json Report() {
  return Json::parse(R"({"roughscan_version": "0.1.0", "scenario": "crossing <1>", "seed": 3,
    "backend": "sim", "frames": 10, "frames_requested": 12, "scales_m": [0.02, 0.1],
    "roughness": {"estimated_std_m": [0.003, 0.0285], "true_std_m": [0.0011, 0.03],
                  "std_ci95_m": [[0.0025, 0.0035], [0.027, 0.0301]],
                  "ground_true_std_m": [0.001, 0.0301], "paired_true_std_m": [0.0011, 0.03],
                  "relative_error": [2.0, -0.0532]},
    "profile": {"height_rmse_m": 0.0004, "detected_fraction": 0.97, "visible_rows": 100,
                "hidden_fraction": 0.015},
    "measurement": {"measured_frames": 9},
    "timing": {"core_ms_per_frame_median": 0.2, "render_ms_per_frame_median": null},
    "boundary": {"scale_m": 0.1, "true_edges_m": [0.5, 0.8], "estimated_edges_m": [0.49, 0.83],
                 "edge_error_m": [-0.01, 0.03], "max_abs_edge_error_m": 0.03,
                 "tolerance_m": 0.05, "within_tolerance": true},
    "config": {"backend": "sim", "sensor": {"laser": {"power_mw": 1.0}}},
    "warnings": [{"code": "terrain_edge", "message": "the robot reached the edge"}],
    "checks": [{"metric": "boundary.max_abs_edge_error_m", "op": "le", "threshold": 0.05,
                "why": "edges within 5 cm", "value": 0.030000000000000002, "passed": true},
               {"metric": "frames", "op": "gt", "threshold": 100, "why": "", "value": 10,
                "passed": false}]})");
}

TEST(ReportHtmlTest, HasVerdictsWarningsSignedErrorsLinksAndNoFiguresSentence) {
  const fs::path dir = fs::temp_directory_path() / ("report_html_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Scenario scenario;
  scenario.source.file = dir / "s.yaml";
  std::ofstream(scenario.source.file) << "# The crossing: two edges.\n# Second line.\n#\n"
                                      << "# Run it.\nname: x\n";
  const std::string h = ReportHtml(dir, Report(), scenario);
  for (const char* part :
       {"<h1>crossing &lt;1&gt;</h1>", "10 of 12 frames", "<a href='report.json'>",
        "<a href='series.csv'>", "<p class='description'>The crossing: two edges. Second line.</p>",
        "<p class='description'>Run it.</p>", "<th>sensor.laser.power_mw</th><td>1.0</td>",
        "<td class='pass'>PASS</td><td>boundary.max_abs_edge_error_m</td><td>0.03</td><td>le "
        "0.05</td><td>edges within 5 cm</td>",
        "<td class='fail'>FAIL</td><td>frames</td><td>10</td><td>gt 100</td>",
        "<b>warning [terrain_edge]</b>: the robot reached the edge",
        "<td>0.490 m</td><td>-1.0 cm</td>", "<td>+200.0 %</td>", "<td>-5.3 %</td>",
        "No figures in this run"})
    EXPECT_NE(h.find(part), std::string::npos) << part << "\n" << h;
  EXPECT_EQ(h.find("e+"), std::string::npos);  // no exponent notation anywhere
  // With a figure: its caption.
  fs::create_directories(dir / "figures");
  std::ofstream(dir / "figures" / "multiscale_std.png") << "png";
  const std::string f = ReportHtml(dir, Report(), scenario);
  EXPECT_NE(f.find("<img src='figures/multiscale_std.png'"), std::string::npos);
  EXPECT_NE(f.find(FigureCaption("multiscale_std.png")), std::string::npos);
  EXPECT_EQ(FigureCaption("unknown.png"), "");
  fs::remove_all(dir);
}

TEST(ReportHtmlTest, TerminalTablesLeadWithTheKindAndKeepSigns) {
  const Json r = Report();
  const std::vector<SummarySection> head = HeadlineSections(r);
  ASSERT_EQ(head.size(), 1u);
  EXPECT_EQ(SectionText(head[0]),
            "  edges at 100 mm: within tolerance: largest error +3.0 cm, tolerance +-5.0 cm\n"
            "    true edge  located    error\n"
            "      0.500 m  0.490 m  -1.0 cm\n"
            "      0.800 m  0.830 m  +3.0 cm\n");
  EXPECT_EQ(SectionText(RoughnessSection(r, true)),
            "  roughness of the whole run (every surface met, averaged together): height RMSE "
            "0.400 mm, stripe found on 97.0 % of visible rows, 1.5 % of the stripe hidden from the "
            "camera\n"
            "     scale    est std  95 % interval (mm)  ground std  paired std  error vs ground\n"
            "     20 mm   3.000 mm         2.500-3.500    1.000 mm    1.100 mm         +200.0 %\n"
            "    100 mm  28.500 mm       27.000-30.100   30.100 mm   30.000 mm           -5.3 %\n");
  // With the occlusion correction on, a line says the estimate includes its factor.
  Json corrected = Report();
  corrected["roughness"]["occlusion_gain"] = 2.0;
  corrected["roughness"]["occlusion_missing_fraction"] = 0.126;
  corrected["roughness"]["occlusion_factor"] = 1.252;
  const std::string text = SectionText(RoughnessSection(corrected, true));
  EXPECT_NE(text.find("\n    est std includes the occlusion factor x1.252 (12.6 % of the "
                      "profiles' rows without a height, processing.occlusion_gain 2)\n"),
            std::string::npos)
      << text;
  corrected["roughness"]["occlusion_factor"] = 1.0;  // off: no line
  EXPECT_EQ(SectionText(RoughnessSection(corrected, true)).find("occlusion"), std::string::npos);
  TextTable t;
  t.AddColumn("a", {"x<y"});
  EXPECT_EQ(t.RenderHtml(), "<table><tr><th>a</th></tr>\n<tr><td>x&lt;y</td></tr>\n</table>\n");
}

// A navigation run that never stood on the path has no cross-track error (null in
// report.json): the headline shows "-" for it instead of failing the run at its end.
TEST(ReportHtmlTest, NavigationHeadlineOfARunThatNeverReachedThePath) {
  Json r = Report();
  r.erase("boundary");
  r["navigation"] = Json::parse(R"({"distance_followed_m": 0.0, "on_path_fraction": 0.0,
    "cross_track_error_mean_m": null, "cross_track_error_max_m": null, "driven_m": 1.14,
    "surveys": 3, "stop": "frame_budget"})");
  const std::vector<SummarySection> head = HeadlineSections(r);
  ASSERT_EQ(head.size(), 1u);
  EXPECT_EQ(head[0].lines.at(0),
            "followed 0.000 m of the path (driven 1.140 m), on path 0.0 %, cross-track - mean, - "
            "max; 3 surveys; stopped by frame_budget");
  EXPECT_NO_THROW(ReportHtml("/nonexistent", r, Scenario{}));
}

TEST(ReportHtmlTest, ProfileParametersAndTheCameraFrame) {
  Json r = Report();
  r["profile_parameters"] = Json::parse(R"({"profiles": 20,
    "measured": {"ra_m": 0.0012, "rq_m": 0.0015, "rsk": -0.1, "rku": 3.2, "rz_m": 0.006,
                 "correlation_length_m": 0.0123, "psd_slope": -2.5, "psd_hurst": 0.75},
    "true": {"ra_m": 0.0011, "rq_m": 0.0014, "rsk": -0.05, "rku": 3.0, "rz_m": 0.0055,
             "correlation_length_m": 0.0121, "psd_slope": -2.4, "psd_hurst": 0.7}})");
  r["scaling_exponent"] = Json::parse(R"({"measured": {"slope": 0.71, "ci95": [0.65, 0.77]},
    "true": {"slope": 0.7, "ci95": [null, null]}, "scenario_hurst": 0.7})");
  r["stripe_frame"] = Json::parse(R"({"frame": 6, "rows_found": 410, "mean_confidence": 0.913})");
  // The section: the Hurst line, then one row per parameter, measured vs true.
  const std::string text = SectionText(ProfileParametersSection(r));
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "  profile parameters (docs/roughness.md): scaling exponent (Hurst) 0.710 [0.650, "
            "0.770], true 0.700, scenario H = 0.70");
  EXPECT_NE(text.find("Ra (mm)     1.200  1.100"), std::string::npos) << text;
  EXPECT_NE(text.find("corr. length (mm)      12.3   12.1"), std::string::npos) << text;
  EXPECT_TRUE(ProfileParametersSection(Report()).title.empty());
  // The camera frame is embedded only when its PNG is there.
  const fs::path dir = fs::temp_directory_path() / ("report_frame_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Scenario scenario;
  EXPECT_EQ(ReportHtml(dir, r, scenario).find("stripe_frame.png"), std::string::npos);
  std::ofstream(dir / "stripe_frame.png") << "png";
  const std::string h = ReportHtml(dir, r, scenario);
  EXPECT_NE(h.find("<img src='stripe_frame.png'"), std::string::npos);
  EXPECT_NE(h.find("frame 6, the stripe found on 410 rows (mean confidence 0.91)"),
            std::string::npos);
  EXPECT_NE(h.find("<td>Rku</td><td>3.20</td><td>3.00</td>"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roughscan::app
