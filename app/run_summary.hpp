// The terminal summary of `roughscan run` (issue 20): it leads with the scores of the
// scenario's kind, read from report.json's sections (app/experiments.hpp), then the
// whole-run roughness table:
//   boundary        the located edges against the true ones, signed error, tolerance
//   classification  accuracy over the settled frames, per-class recall, the alternative
//   survey          one row per surface: frames, measured / true std at three scales,
//                   signed error at the headline scale (the whole-run table averages the
//                   surfaces together, so it is printed second and says so)
//   stages          the frame whose stages were kept
// Tables are TextTable: a column is a header and one cell per row, so a section that
// gains a report key (a noise floor, an interval) gains one AddColumn line.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/report.hpp"

namespace roughscan::app {

// A table of text cells: right-aligned plain text for the terminal, or an HTML table.
class TextTable {
 public:
  void AddColumn(std::string header, std::vector<std::string> cells);
  bool empty() const { return headers_.empty(); }
  // The table's lines, each starting with `indent`.
  std::string Render(const std::string& indent) const;
  // <table> with a header row; cells HTML-escaped.
  std::string RenderHtml() const;

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> columns_;
};

// One block of the summary: a title, sentences, and a table (any may be empty).
struct SummarySection {
  std::string title;
  std::vector<std::string> lines;
  TextTable table;
};

// "1.234 mm" from metres; "-" for null.
std::string MillimetreCell(const Json& metres);
// "+12.3 %" from a fraction (sign always shown); "-" for null.
std::string SignedPercentCell(const Json& fraction);
// Text with &, <, >, ' and " escaped for HTML.
std::string HtmlEscape(const std::string& text);

// The kind's headline sections, in this order: navigation, edges, classification, survey,
// stages (none for a plain run).
std::vector<SummarySection> HeadlineSections(const Json& report);
// The whole-run roughness table (scale, measured std, true std, signed error) and the
// profile line.
SummarySection RoughnessSection(const Json& report, bool after_headlines);
// "  title: first line\n    more lines\n    table".
std::string SectionText(const SummarySection& section);

// The whole summary: first line, headlines, roughness table, profile, timing, report path
// and the figures note.
void PrintRunSummary(std::FILE* out, const Json& report, const std::filesystem::path& report_path,
                     const std::string& figures_note);

}  // namespace roughscan::app
