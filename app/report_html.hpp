// report.html (issue 20): the run as a report a reader can open first. Written by every
// run kind (plain, experiments, navigation), with or without figures, from report.json's
// content and the scenario file:
//   the scenario's name and description (the comment block at the top of its file), the
//   key settings, the verdicts (the scenario's checks, PASS/FAIL) and the warnings, the
//   kind's headline scores, the whole-run roughness table with signed errors, every figure
//   in figures/ with a caption that says what to look for, and links to report.json and
//   series.csv. Tables come from app/run_summary.hpp, the same as the terminal summary.
#pragma once

#include <filesystem>
#include <string>

#include "app/report.hpp"
#include "app/scenario.hpp"

namespace roughscan::app {

// The comment block at the top of a scenario file, '#' and one space removed, joined into
// paragraphs at blank comment lines; empty when the file has none or cannot be read.
std::string ScenarioDescription(const std::filesystem::path& scenario_file);

// What to look for in a figure roughscan writes, by file name ("" for an unknown one).
std::string FigureCaption(const std::string& file_name);

// The text of report.html for `report`, with the figures found in out_dir/figures.
std::string ReportHtml(const std::filesystem::path& out_dir, const Json& report,
                       const Scenario& scenario);

// Writes out_dir/report.html atomically.
void WriteReportHtml(const std::filesystem::path& out_dir, const Json& report,
                     const Scenario& scenario);

}  // namespace roughscan::app
