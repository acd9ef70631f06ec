// `roughscan analyze PROFILE.csv [--scales-m A,B,...] [--detrend ls|huber|tukey|theil-sen]`
// (docs/design.md §7): the multiscale roughness of a user's own profile, as JSON on stdout.
// The CSV has a header naming the columns `x_m` and `z_m` (any order, other columns
// ignored); an empty field or `nan` is a missing sample.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "core/measure/processing_config.hpp"

namespace roughscan::app {

struct ProfileCsv {
  std::vector<double> x_m;
  std::vector<double> z_m;
};

// Reads a profile CSV. Throws InputError with one line naming `path`, the line and the
// fault: missing file, empty file, missing header, no samples, bad number, wrong field count.
ProfileCsv ReadProfileCsv(const std::string& path);

struct AnalyzeOptions {
  std::string profile_path;
  std::vector<double> scales_m;  // empty: the processing default (docs/roughness.md)
  core::Detrend detrend = core::ProcessingConfig{}.detrend;
};

// Runs the verb: writes the JSON document to `out`; returns the exit code.
int RunAnalyze(const AnalyzeOptions& options, std::ostream& out);

// Parses "A,B,..." (metres, each > 0, strictly increasing); throws InputError.
std::vector<double> ParseScalesList(const std::string& text);

}  // namespace roughscan::app
