#include "app/verb_analyze.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <span>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/profile_parameters_json.hpp"
#include "app/verbs.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/measure/noise_floor.hpp"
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

// `text` without leading and trailing blanks, tabs and carriage returns.
std::string_view Trim(std::string_view text) {
  const auto b = text.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = text.find_last_not_of(" \t\r");
  return text.substr(b, e - b + 1);
}

// A number, or NaN for an empty field or "nan" (any case); `ok` false when the field is
// not a finite number (trailing characters, out of range, inf).
double ParseNumber(std::string_view text, bool& ok) {
  ok = true;
  if (text.empty()) return kNaN;
  if (text.size() == 3 && (text[0] | 0x20) == 'n' && (text[1] | 0x20) == 'a' &&
      (text[2] | 0x20) == 'n')
    return kNaN;
  // from_chars takes no leading '+', strtod did: keep accepting it.
  if (text.front() == '+' && text.size() > 1 && text[1] != '-') text.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) ok = false;
  return v;
}

std::string Where(const std::string& path, std::size_t line) {
  return path + ":" + std::to_string(line);
}

// JSON number or null for NaN.
nlohmann::json NumberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

// The whole file (or standard input for "-") in one block read.
std::string ReadAll(const std::string& path) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (!f) throw MissingFileError(path + ": cannot open profile file");
  std::string text;
  if (f != stdin && std::fseek(f, 0, SEEK_END) == 0) {
    const long size = std::ftell(f);
    if (size > 0) text.reserve(static_cast<std::size_t>(size));
    std::rewind(f);
  }
  char block[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(block, 1, sizeof block, f)) > 0) text.append(block, n);
  const bool failed = std::ferror(f) != 0;
  if (f != stdin) std::fclose(f);
  if (failed) throw InputError(path + ": read error");
  return text;
}

// Throws unless the finite x of the profile are strictly monotonic (one direction) and at
// least one height is finite. Sample i is named `path:lines[i]` (a file) or `path[i]` (arrays
// in memory: `lines` empty).
void CheckSamples(std::span<const double> x_m, std::span<const double> z_m,
                  std::span<const std::size_t> lines, const std::string& path) {
  const auto where = [&](std::size_t i) {
    return lines.empty() ? path + "[" + std::to_string(i) + "]" : Where(path, lines[i]);
  };
  const auto ref = [&](std::size_t i) {
    return lines.empty() ? "sample " + std::to_string(i) : "line " + std::to_string(lines[i]);
  };
  int direction = 0;
  double previous = kNaN;
  std::size_t previous_i = 0;
  bool any_height = false;
  for (std::size_t i = 0; i < x_m.size(); ++i) {
    any_height = any_height || std::isfinite(z_m[i]);
    const double x = x_m[i];
    if (!std::isfinite(x)) continue;
    if (std::isfinite(previous)) {
      if (x == previous)
        throw InputError(where(i) + ": x_m " + nlohmann::json(x).dump() + " repeats " +
                         ref(previous_i) + "; x must be strictly monotonic");
      const int d = x > previous ? 1 : -1;
      if (direction != 0 && d != direction)
        throw InputError(where(i) + ": x_m " + nlohmann::json(x).dump() +
                         (direction > 0 ? " decreases" : " increases") + " after " +
                         nlohmann::json(previous).dump() + " (" + ref(previous_i) +
                         "); x must be strictly monotonic");
      direction = d;
    }
    previous = x;
    previous_i = i;
  }
  if (!any_height)
    throw InputError(path + ": no finite z_m among " + std::to_string(z_m.size()) +
                     " samples (all empty or nan)");
}

// One profile's result as the verb's JSON object.
nlohmann::json ResultJson(const std::string& path, std::span<const double> x_m,
                          std::span<const double> z_m, core::Detrend detrend,
                          const core::MultiscaleResult& result, const core::HeightNoise& noise,
                          const std::vector<core::ScaleRoughness>& roughness) {
  int valid = 0;
  for (std::size_t i = 0; i < x_m.size(); ++i)
    valid += std::isfinite(x_m[i]) && std::isfinite(z_m[i]);
  nlohmann::json doc;
  doc["profile"] = path;
  doc["detrend"] = std::string(core::ChoiceName(detrend));
  doc["samples"] = x_m.size();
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
  // Noise floor, corrected std and 95 % intervals (core/measure/noise_floor.hpp).
  doc["height_noise_std_m"] = NumberOrNull(std::sqrt(noise.variance_m2));
  const auto pair = [](double lo, double hi) {
    return nlohmann::json::array({NumberOrNull(lo), NumberOrNull(hi)});
  };
  for (const char* key : {"noise_floor_std_m", "corrected_std_m", "std_ci95_m",
                          "corrected_std_ci95_m", "corrected_upper_bound"})
    doc[key] = nlohmann::json::array();
  for (const core::ScaleRoughness& r : roughness) {
    doc["noise_floor_std_m"].push_back(NumberOrNull(r.noise_floor_std_m));
    doc["corrected_std_m"].push_back(NumberOrNull(r.corrected_std_m));
    doc["std_ci95_m"].push_back(pair(r.std_ci_low_m, r.std_ci_high_m));
    doc["corrected_std_ci95_m"].push_back(pair(r.corrected_ci_low_m, r.corrected_ci_high_m));
    doc["corrected_upper_bound"].push_back(r.upper_bound);
  }
  return doc;
}

// Shortest round-trip text of a number, empty for NaN (the CSV's missing value).
std::string CsvNumber(double v) {
  if (!std::isfinite(v)) return "";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string();
}

}  // namespace

ProfileCsv ParseProfileCsv(std::string_view text, const std::string& path) {
  // Lines one at a time over the buffer; line numbers count from 1.
  std::size_t pos = 0, line_no = 0;
  const auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    const std::size_t nl = text.find('\n', pos);
    const std::size_t end = nl == std::string_view::npos ? text.size() : nl;
    line = text.substr(pos, end - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    return true;
  };
  // Header: the first non-blank line names the columns.
  std::string_view line;
  bool have_header = false;
  int x_col = -1, z_col = -1;
  std::size_t field_count = 0;
  while (next_line(line)) {
    if (Trim(line).empty()) continue;
    const auto fields = SplitFields(std::string(line));
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i] == "x_m") x_col = static_cast<int>(i);
      if (fields[i] == "z_m") z_col = static_cast<int>(i);
    }
    if (x_col < 0 || z_col < 0)
      throw InputError(Where(path, line_no) + ": expected a header naming columns x_m,z_m, got '" +
                       std::string(line) + "'");
    field_count = fields.size();
    have_header = true;
    break;
  }
  if (!have_header) throw InputError(path + ": empty file, expected a header line 'x_m,z_m'");

  // Rows: split on commas in place, parse the two columns with from_chars.
  ProfileCsv profile;
  std::vector<std::size_t> lines;
  const std::size_t guess = (text.size() - pos) / 16 + 1;
  profile.x_m.reserve(guess);
  profile.z_m.reserve(guess);
  lines.reserve(guess);
  std::string_view x_field, z_field;
  while (next_line(line)) {
    if (Trim(line).empty()) continue;
    std::size_t fields = 0, start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
      const int col = static_cast<int>(fields);
      if (col == x_col) x_field = Trim(line.substr(start, end - start));
      if (col == z_col) z_field = Trim(line.substr(start, end - start));
      ++fields;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (fields != field_count)
      throw InputError(Where(path, line_no) + ": expected " + std::to_string(field_count) +
                       " fields like the header, got " + std::to_string(fields));
    bool ok = true;
    const double x = ParseNumber(x_field, ok);
    if (!ok)
      throw InputError(Where(path, line_no) + ": x_m is not a number: '" + std::string(x_field) +
                       "'");
    const double z = ParseNumber(z_field, ok);
    if (!ok)
      throw InputError(Where(path, line_no) + ": z_m is not a number: '" + std::string(z_field) +
                       "'");
    profile.x_m.push_back(x);
    profile.z_m.push_back(z);
    lines.push_back(line_no);
  }
  if (profile.x_m.size() < 3)
    throw InputError(path + ": " + std::to_string(profile.x_m.size()) +
                     " samples after the header, need at least 3 rows of x_m,z_m");
  CheckSamples(profile.x_m, profile.z_m, lines, path);
  return profile;
}

void CheckProfileArrays(std::span<const double> x_m, std::span<const double> z_m,
                        const std::string& name) {
  if (x_m.size() != z_m.size())
    throw InputError(name + ": x_m has " + std::to_string(x_m.size()) + " samples but z_m has " +
                     std::to_string(z_m.size()));
  if (x_m.size() < 3)
    throw InputError(name + ": " + std::to_string(x_m.size()) + " samples, need at least 3");
  CheckSamples(x_m, z_m, {}, name);
}

nlohmann::json AnalyzeProfile(const std::string& name, std::span<const double> x_m,
                              std::span<const double> z_m, core::MultiscaleVariance& kernel,
                              core::Detrend detrend) {
  core::MultiscaleResult result;
  kernel.Compute(x_m, z_m, result);
  // A scale narrower than 3 samples has no detrended variance (docs/design.md §5); a
  // profile shorter than the smallest window has none at any scale.
  for (std::size_t k = 0; k < result.scales_m.size(); ++k) {
    const double n = std::round(result.scales_m[k] / result.dx_m);
    if (std::isfinite(n) && n < 3)
      throw InputError(name + ": scale " + CsvNumber(result.scales_m[k]) + " m is " +
                       std::to_string(static_cast<long long>(n)) +
                       " sample(s) at the profile's spacing " + CsvNumber(result.dx_m) +
                       " m; each scale needs >= 3 samples (--scales-m)");
  }
  if (!result.scales_m.empty() && result.samples.front() == 0)
    throw InputError(
        name + ": " + std::to_string(x_m.size()) + " samples are fewer than the smallest window (" +
        CsvNumber(result.scales_m.front()) + " m at spacing " + CsvNumber(result.dx_m) + " m)");
  // The noise floor, corrected std and 95 % intervals (core/measure/noise_floor.hpp).
  std::vector<double> scratch;
  const core::HeightNoise noise = core::EstimateHeightNoise(x_m, z_m, scratch);
  const auto roughness = core::ProfileRoughness(kernel, x_m, z_m, result, noise);
  nlohmann::json doc = ResultJson(name, x_m, z_m, detrend, result, noise, roughness);
  AddProfileParametersJson(x_m, z_m, result, doc);  // Ra, Rq, ..., Hurst (issue 20)
  return doc;
}

ProfileCsv ReadProfileCsv(const std::string& path) {
  const std::string text = ReadAll(path);
  return ParseProfileCsv(text, path);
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
  const std::vector<double> scales =
      options.scales_m.empty() ? core::ProcessingConfig{}.scales_m : options.scales_m;
  const core::Detrend detrend = options.detrend;
  if (options.profile_paths.empty()) throw InputError("analyze: no profile file given");
  core::MultiscaleVariance kernel(scales, detrend);

  // Every profile is read and checked before anything is printed.
  std::vector<nlohmann::json> docs;
  for (const std::string& path : options.profile_paths) {
    const ProfileCsv profile = ReadProfileCsv(path);
    docs.push_back(AnalyzeProfile(path, profile.x_m, profile.z_m, kernel, detrend));
  }

  if (options.format == AnalyzeFormat::kCsv) {
    out << "profile,detrend,scale_m,variance_m2,std_m,windows,window_samples,noise_floor_std_m,"
           "corrected_std_m,std_ci_low_m,std_ci_high_m,corrected_ci_low_m,corrected_ci_high_m,"
           "corrected_upper_bound\n";
    for (const auto& doc : docs)
      for (std::size_t k = 0; k < doc["scales_m"].size(); ++k) {
        const auto number = [&](const char* key) {
          const auto& v = doc[key][k];
          return v.is_number() ? CsvNumber(v.get<double>()) : std::string();
        };
        out << doc["profile"].get<std::string>() << ',' << doc["detrend"].get<std::string>() << ','
            << number("scales_m") << ',' << number("variance_m2") << ',' << number("std_m") << ','
            << doc["windows"][k].get<long long>() << ','
            << doc["window_samples"][k].get<long long>() << ',' << number("noise_floor_std_m")
            << ',' << number("corrected_std_m");
        for (const char* key : {"std_ci95_m", "corrected_std_ci95_m"})
          for (int end = 0; end < 2; ++end) {
            const auto& v = doc[key][k][end];
            out << ',' << (v.is_number() ? CsvNumber(v.get<double>()) : std::string());
          }
        out << ',' << (doc["corrected_upper_bound"][k].get<bool>() ? 1 : 0) << '\n';
      }
    return 0;
  }
  if (docs.size() == 1)
    out << docs.front().dump(2) << "\n";
  else
    out << nlohmann::json(docs).dump(2) << "\n";
  return 0;
}

void AddAnalyzeVerb(CLI::App& root, VerbAction& action) {
  auto* verb = root.add_subcommand(
      "analyze",
      "Multiscale detrended roughness of profile CSVs (columns x_m,z_m), as JSON or CSV");
  auto options = std::make_shared<AnalyzeOptions>();
  auto scales_text = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("json");
  verb->add_option("PROFILE", options->profile_paths,
                   "CSV files with a header naming x_m and z_m ('-': standard input)")
      ->required();
  verb->add_option("--scales-m", *scales_text,
                   "window widths in metres, comma separated (default 0.01,...,0.18)");
  auto detrend_text = std::make_shared<std::string>(core::ChoiceName(options->detrend));
  verb->add_option("--detrend", *detrend_text, "trend removed in each window")
      ->check(CLI::IsMember(core::ChoiceSpellings<core::Detrend>()));
  verb->add_option("--format", *format,
                   "json (one object per profile; an array for several) or csv (one row per "
                   "profile and scale)")
      ->check(CLI::IsMember({"json", "csv"}));
  verb->callback([options, scales_text, detrend_text, format, &action] {
    action = [options, scales_text, detrend_text, format] {
      if (!scales_text->empty()) options->scales_m = ParseScalesList(*scales_text);
      try {
        options->detrend = core::ParseChoiceOrThrow<core::Detrend>(*detrend_text, "detrend");
      } catch (const std::invalid_argument& e) {
        throw InputError(std::string("--detrend: ") + e.what());
      }
      options->format = *format == "csv" ? AnalyzeFormat::kCsv : AnalyzeFormat::kJson;
      return RunAnalyze(*options, std::cout);
    };
  });
}

}  // namespace roughscan::app
