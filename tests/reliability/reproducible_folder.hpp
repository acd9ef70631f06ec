// A folder's files, hashed after taking out the documented timings (docs/reliability.md,
// "Reproducible files"): top-level `timing` of every .json file, `timing.*` columns of
// sweep.csv, the `<p class="timing">...</p>` element of report.html. The captured
// .NAME.stdout/.stderr files of process_control.hpp are skipped.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/reliability/run_roughscan.hpp"

namespace roughscan::reliability {

using FolderHashes = std::map<std::string, std::uint64_t>;  // relative name -> FNV-1a 64

inline std::uint64_t Fnv1a64(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

// sweep.csv without its timing.* columns (no cell of the table holds a comma).
inline std::string CsvWithoutTimingColumns(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  std::vector<bool> keep;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (header) {
      for (const auto& c : cells) keep.push_back(c.rfind("timing.", 0) != 0);
      header = false;
    }
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

inline std::string WithoutTimings(const std::filesystem::path& file) {
  std::string text = ReadText(file);
  const std::string name = file.filename().string();
  if (file.extension() == ".json") {
    nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
    if (j.is_object()) j.erase("timing");
    return j.dump(1);
  }
  if (name == "sweep.csv") return CsvWithoutTimingColumns(text);
  if (name == "report.html") {
    const std::size_t a = text.find("<p class=\"timing\">");
    if (a != std::string::npos) text.erase(a, text.find("</p>", a) + 4 - a);
  }
  return text;
}

inline FolderHashes HashFolder(const std::filesystem::path& dir) {
  FolderHashes hashes;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string rel = std::filesystem::relative(e.path(), dir).string();
    if (!e.is_regular_file() || rel.front() == '.') continue;
    hashes[rel] = Fnv1a64(WithoutTimings(e.path()));
  }
  return hashes;
}

}  // namespace roughscan::reliability
