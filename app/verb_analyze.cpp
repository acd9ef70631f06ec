#include "app/verb_analyze.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/verbs.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/processing_config.hpp"

namespace roughscan::app {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Splits one CSV line on commas (no quoting: the columns are numbers), trimming blanks and
// a trailing carriage return.
std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    fields.push_back(b == std::string::npos ? std::string() : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

// A number, or NaN for an empty field or "nan" (any case); nullopt-like failure via ok.
double ParseNumber(const std::string& text, bool& ok) {
  ok = true;
  if (text.empty()) return kNaN;
  std::string lower;
  for (char c : text)
    lower.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  if (lower == "nan") return kNaN;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) ok = false;
  return v;
}

std::string Where(const std::string& path, int line) { return path + ":" + std::to_string(line); }

// JSON number or null for NaN.
nlohmann::json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

ProfileCsv ReadProfileCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open profile file");
  std::string line;
  int line_no = 0;
  // Header: the first non-blank line names the columns.
  bool have_header = false;
  int x_col = -1, z_col = -1;
  std::size_t field_count = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto fields = SplitFields(line);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i] == "x_m") x_col = static_cast<int>(i);
      if (fields[i] == "z_m") z_col = static_cast<int>(i);
    }
    if (x_col < 0 || z_col < 0)
      throw InputError(Where(path, line_no) + ": expected a header naming columns x_m,z_m, got '" +
                       line + "'");
    field_count = fields.size();
    have_header = true;
    break;
  }
  if (!have_header) throw InputError(path + ": empty file, expected a header line 'x_m,z_m'");
  ProfileCsv profile;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto fields = SplitFields(line);
    if (fields.size() != field_count)
      throw InputError(Where(path, line_no) + ": expected " + std::to_string(field_count) +
                       " fields like the header, got " + std::to_string(fields.size()));
    bool ok = true;
    const double x = ParseNumber(fields[x_col], ok);
    if (!ok)
      throw InputError(Where(path, line_no) + ": x_m is not a number: '" + fields[x_col] + "'");
    const double z = ParseNumber(fields[z_col], ok);
    if (!ok)
      throw InputError(Where(path, line_no) + ": z_m is not a number: '" + fields[z_col] + "'");
    profile.x_m.push_back(x);
    profile.z_m.push_back(z);
  }
  if (profile.x_m.size() < 3)
    throw InputError(path + ": " + std::to_string(profile.x_m.size()) +
                     " samples after the header, need at least 3 rows of x_m,z_m");
  return profile;
}

std::vector<double> ParseScalesList(const std::string& text) {
  std::vector<double> scales;
  for (const auto& field : SplitFields(text)) {
    bool ok = true;
    const double v = ParseNumber(field, ok);
    if (!ok || !(v > 0))
      throw InputError("--scales-m: each scale must be a number > 0 (metres), got '" + field + "'");
    if (!scales.empty() && !(v > scales.back()))
      throw InputError("--scales-m: scales must be strictly increasing, got '" + text + "'");
    scales.push_back(v);
  }
  if (scales.empty())
    throw InputError("--scales-m: expected A,B,... in metres, got '" + text + "'");
  return scales;
}

int RunAnalyze(const AnalyzeOptions& options, std::ostream& out) {
  const ProfileCsv profile = ReadProfileCsv(options.profile_path);
  const std::vector<double> scales =
      options.scales_m.empty() ? core::ProcessingConfig{}.scales_m : options.scales_m;
  const core::Detrend detrend = options.detrend;
  core::MultiscaleVariance kernel(scales, detrend);
  core::MultiscaleResult result;
  kernel.Compute(profile.x_m, profile.z_m, result);

  int valid = 0;
  for (std::size_t i = 0; i < profile.x_m.size(); ++i)
    valid += std::isfinite(profile.x_m[i]) && std::isfinite(profile.z_m[i]);
  nlohmann::json doc;
  doc["profile"] = options.profile_path;
  doc["detrend"] = std::string(core::ChoiceName(detrend));
  doc["samples"] = profile.x_m.size();
  doc["valid_samples"] = valid;
  doc["dx_m"] = NumberOrNull(result.dx_m);
  doc["scales_m"] = result.scales_m;
  doc["variance_m2"] = nlohmann::json::array();
  doc["std_m"] = nlohmann::json::array();
  for (double v : result.variance_m2) {
    doc["variance_m2"].push_back(NumberOrNull(v));
    doc["std_m"].push_back(NumberOrNull(std::sqrt(v)));
  }
  doc["windows"] = result.windows;
  doc["window_samples"] = result.samples;
  out << doc.dump(2) << "\n";
  return 0;
}

void AddAnalyzeVerb(CLI::App& root, VerbAction& action) {
  auto* verb = root.add_subcommand(
      "analyze", "Multiscale detrended roughness of a profile CSV (columns x_m,z_m), as JSON");
  auto options = std::make_shared<AnalyzeOptions>();
  auto scales_text = std::make_shared<std::string>();
  verb->add_option("PROFILE", options->profile_path, "CSV with a header naming x_m and z_m")
      ->required();
  verb->add_option("--scales-m", *scales_text,
                   "window widths in metres, comma separated (default 0.01,...,0.18)");
  auto detrend_text = std::make_shared<std::string>(core::ChoiceName(options->detrend));
  verb->add_option("--detrend", *detrend_text, "trend removed in each window")
      ->check(CLI::IsMember(core::ChoiceSpellings<core::Detrend>()));
  verb->callback([options, scales_text, detrend_text, &action] {
    action = [options, scales_text, detrend_text] {
      if (!scales_text->empty()) options->scales_m = ParseScalesList(*scales_text);
      try {
        options->detrend = core::ParseChoiceOrThrow<core::Detrend>(*detrend_text, "detrend");
      } catch (const std::invalid_argument& e) {
        throw InputError(std::string("--detrend: ") + e.what());
      }
      return RunAnalyze(*options, std::cout);
    };
  });
}

}  // namespace roughscan::app
