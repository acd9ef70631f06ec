#include "app/sweep_store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

#include "app/verbs.hpp"

namespace roughscan::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kManifestFormat = "roughscan-sweep/1";

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Syncs a file or directory to disk (best effort: a SIGKILL needs no fsync, a power cut
// does).
void SyncPath(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Shortest decimal text that reads back to the same double.
std::string FormatDouble(double value) {
  if (!std::isfinite(value)) return "";
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  return ec == std::errc() ? std::string(buf, ptr) : "";
}

// Millimetre label of a scale as in series.csv: 0.1 m -> "100mm", 0.0125 m -> "12.5mm".
std::string ScaleLabel(double scale_m) {
  const double mm = std::round(scale_m * 1e6) / 1e3;
  return FormatDouble(mm) + "mm";
}

// Flattens report.json into dotted scalar cells (see BuildTable).
using Cells = std::vector<std::pair<std::string, std::string>>;
void Flatten(const json& node, const std::string& prefix, const std::vector<double>& scales_m,
             Cells& out) {
  if (node.is_object()) {
    for (const auto& [k, v] : node.items()) {
      Flatten(v, prefix.empty() ? k : prefix + "." + k, scales_m, out);
    }
  } else if (node.is_array()) {
    const bool numeric = std::all_of(node.begin(), node.end(),
                                     [](const json& e) { return e.is_number() || e.is_null(); });
    if (!numeric || node.empty()) return;
    const bool per_scale = node.size() == scales_m.size();
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string name =
          prefix + "." + (per_scale ? ScaleLabel(scales_m[i]) : std::to_string(i));
      Flatten(node[i], name, scales_m, out);
    }
  } else if (node.is_boolean()) {
    out.emplace_back(prefix, node.get<bool>() ? "1" : "0");
  } else if (node.is_number_integer()) {
    out.emplace_back(prefix, node.is_number_unsigned() ? std::to_string(node.get<std::uint64_t>())
                                                       : std::to_string(node.get<std::int64_t>()));
  } else if (node.is_number_float()) {
    out.emplace_back(prefix, FormatDouble(node.get<double>()));
  } else if (node.is_null()) {
    out.emplace_back(prefix, "");
  }
}

std::string CsvCell(const std::string& cell) {
  if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
  std::string out = "\"";
  for (char c : cell) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// Links a finished run's files into `to` (hard links, or copies across file systems).
void LinkTree(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::create_hard_links, ec);
  if (ec) {
    fs::remove_all(to);
    fs::copy(from, to, fs::copy_options::recursive);
  }
}

}  // namespace

SweepManifest MakeManifest(const SweepSpec& spec, const std::vector<SweepRun>& runs) {
  SweepManifest m;
  m.name = spec.name;
  m.fingerprint = Hex16(SweepFingerprint(spec, runs));
  m.sweep_file = spec.file.string();
  m.base = spec.base.string();
  for (const SweepAxis& axis : spec.axes) m.axes.push_back(axis.key);
  m.fixed = spec.fixed;
  m.runs = runs;
  return m;
}

void WriteManifest(const fs::path& dir, const SweepManifest& m) {
  json j;
  j["format"] = kManifestFormat;
  j["name"] = m.name;
  j["fingerprint"] = m.fingerprint;
  j["sweep_file"] = m.sweep_file;
  j["base"] = m.base;
  j["axes"] = m.axes;
  j["set"] = json::array();
  for (const auto& [k, v] : m.fixed) j["set"].push_back({k, v});
  j["runs"] = json::array();
  for (const SweepRun& run : m.runs) {
    json values = json::array();
    for (const auto& p : run.params) values.push_back(p.second);
    j["runs"].push_back(
        {{"index", run.index}, {"key", run.key}, {"seed", run.seed}, {"values", values}});
  }
  WriteFileAtomic(dir / "sweep.json", j.dump(1) + "\n");
}

SweepManifest ReadManifest(const fs::path& dir) {
  const fs::path file = dir / "sweep.json";
  if (!fs::exists(file)) {
    throw InputError(file.string() + ": missing (is '" + dir.string() + "' a sweep directory?)");
  }
  SweepManifest m;
  try {
    const json j = json::parse(ReadText(file));
    if (j.at("format").get<std::string>() != kManifestFormat) {
      throw InputError(file.string() + ": format '" + j.at("format").get<std::string>() +
                       "', expected " + kManifestFormat);
    }
    m.name = j.at("name").get<std::string>();
    m.fingerprint = j.at("fingerprint").get<std::string>();
    m.sweep_file = j.at("sweep_file").get<std::string>();
    m.base = j.at("base").get<std::string>();
    m.axes = j.at("axes").get<std::vector<std::string>>();
    for (const auto& kv : j.at("set")) {
      m.fixed.emplace_back(kv.at(0).get<std::string>(), kv.at(1).get<std::string>());
    }
    for (const auto& r : j.at("runs")) {
      SweepRun run;
      run.index = r.at("index").get<std::size_t>();
      run.key = r.at("key").get<std::string>();
      run.seed = r.at("seed").get<std::uint64_t>();
      const auto values = r.at("values").get<std::vector<std::string>>();
      if (values.size() != m.axes.size()) {
        throw InputError(file.string() + ": run '" + run.key + "' has " +
                         std::to_string(values.size()) + " values for " +
                         std::to_string(m.axes.size()) + " axes");
      }
      for (std::size_t a = 0; a < values.size(); ++a) run.params.emplace_back(m.axes[a], values[a]);
      m.runs.push_back(std::move(run));
    }
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": not a sweep manifest: " + e.what());
  }
  return m;
}

fs::path RunsDir(const fs::path& dir) { return dir / "runs"; }

fs::path FinishedRunDir(const fs::path& dir, const std::string& key) { return RunsDir(dir) / key; }

bool IsFinished(const fs::path& dir, const std::string& key) {
  std::error_code ec;
  return fs::is_directory(FinishedRunDir(dir, key), ec);
}

bool IsTimingColumn(const std::string& column) { return column.rfind("timing.", 0) == 0; }

SweepTable BuildTable(const fs::path& dir, const SweepManifest& manifest) {
  // Cells of every finished run; columns in order of first appearance over the runs in
  // canonical order (objects by key, lists by index), so equal run sets give equal tables.
  std::vector<std::pair<const SweepRun*, std::map<std::string, std::string>>> found;
  std::vector<std::string> score_columns;
  std::vector<std::string> timing_columns;
  std::set<std::string> known;
  for (const SweepRun& run : manifest.runs) {
    if (!IsFinished(dir, run.key)) continue;
    const fs::path run_dir = FinishedRunDir(dir, run.key);
    Cells cells;
    try {
      const json report = json::parse(ReadText(run_dir / "report.json"));
      std::vector<double> scales_m;
      if (report.contains("scales_m") && report["scales_m"].is_array()) {
        for (const auto& s : report["scales_m"]) {
          if (s.is_number()) scales_m.push_back(s.get<double>());
        }
      }
      Flatten(report, "", scales_m, cells);
      // The seed has its own column, the scales are in the column names, and the
      // scenario echo (`config`) holds inputs, not scores.
      std::erase_if(cells, [](const auto& c) {
        return c.first == "seed" || c.first.rfind("scales_m.", 0) == 0 ||
               c.first.rfind("config.", 0) == 0;
      });
      const json meta = json::parse(ReadText(run_dir / "sweep_run.json"));
      cells.emplace_back("timing.run_wall_s",
                         FormatDouble(meta.at("timing").at("wall_s").get<double>()));
      cells.emplace_back("timing.run_cpu_s",
                         FormatDouble(meta.at("timing").at("cpu_s").get<double>()));
    } catch (const json::exception& e) {
      throw InputError(run_dir.string() + ": unreadable run result: " + e.what());
    }
    for (const auto& [name, value] : cells) {
      if (!known.insert(name).second) continue;
      if (name == "timing.run_wall_s" || name == "timing.run_cpu_s") continue;
      (IsTimingColumn(name) ? timing_columns : score_columns).push_back(name);
    }
    found.emplace_back(&run, std::map<std::string, std::string>(cells.begin(), cells.end()));
  }

  SweepTable table;
  table.columns = manifest.axes;
  table.columns.push_back("seed");
  table.columns.push_back("run");
  table.columns.insert(table.columns.end(), score_columns.begin(), score_columns.end());
  table.columns.insert(table.columns.end(), timing_columns.begin(), timing_columns.end());
  if (!found.empty()) {
    table.columns.push_back("timing.run_wall_s");
    table.columns.push_back("timing.run_cpu_s");
  }
  const std::size_t fixed_columns = manifest.axes.size() + 2;
  for (const auto& [run, cells] : found) {
    std::vector<std::string> row;
    for (const auto& p : run->params) row.push_back(p.second);
    row.push_back(std::to_string(run->seed));
    row.push_back(run->key);
    for (std::size_t c = fixed_columns; c < table.columns.size(); ++c) {
      const auto it = cells.find(table.columns[c]);
      row.push_back(it == cells.end() ? "" : it->second);
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::string ToCsv(const SweepTable& table) {
  std::string out;
  auto line = [&out](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i) out += ',';
      out += CsvCell(cells[i]);
    }
    out += "\n";
  };
  line(table.columns);
  for (const auto& row : table.rows) line(row);
  return out;
}

SweepTable ParseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> lines;
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  bool any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        cell += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cell += c;
      }
    } else if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      cells.push_back(std::move(cell));
      cell.clear();
      any = true;
    } else if (c == '\n') {
      cells.push_back(std::move(cell));
      cell.clear();
      lines.push_back(std::move(cells));
      cells.clear();
      any = false;
    } else if (c != '\r') {
      cell += c;
      any = true;
    }
  }
  if (any) {
    cells.push_back(std::move(cell));
    lines.push_back(std::move(cells));
  }
  SweepTable table;
  if (lines.empty()) return table;
  table.columns = std::move(lines.front());
  table.rows.assign(std::make_move_iterator(lines.begin() + 1),
                    std::make_move_iterator(lines.end()));
  return table;
}

void WriteFileAtomic(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw std::runtime_error(tmp.string() + ": cannot create: " + std::strerror(errno));
  }
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error(path.string() + ": write failed (" + std::strerror(err) + ")");
    }
    written += static_cast<std::size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error(path.string() + ": rename failed: " + std::strerror(err));
  }
  SyncPath(path.parent_path().empty() ? fs::path(".") : path.parent_path());
}

std::size_t WriteSweepCsv(const fs::path& dir, const SweepManifest& manifest) {
  const SweepTable table = BuildTable(dir, manifest);
  WriteFileAtomic(dir / "sweep.csv", ToCsv(table));
  return table.rows.size();
}

MergeResult MergeSweeps(const std::vector<fs::path>& inputs, const fs::path& out) {
  if (inputs.empty()) throw InputError("sweep merge: no input directories");
  // All inputs must hold the same sweep.
  std::vector<SweepManifest> manifests;
  for (const fs::path& in : inputs) {
    manifests.push_back(ReadManifest(in));
    if (manifests.back().fingerprint != manifests.front().fingerprint) {
      throw InputError(in.string() + ": holds sweep '" + manifests.back().name + "' (fingerprint " +
                       manifests.back().fingerprint + "), not the sweep of " +
                       inputs.front().string() + " (fingerprint " + manifests.front().fingerprint +
                       ")");
    }
  }
  const SweepManifest& manifest = manifests.front();
  fs::create_directories(RunsDir(out));
  if (fs::exists(out / "sweep.json") && ReadManifest(out).fingerprint != manifest.fingerprint) {
    throw InputError(out.string() + ": already holds another sweep; choose another --out");
  }
  WriteManifest(out, manifest);

  // Link each finished run not yet in `out` through a .tmp directory and a rename.
  std::error_code ec;
  for (const fs::path& in : inputs) {
    if (fs::equivalent(in, out, ec)) continue;
    for (const SweepRun& run : manifest.runs) {
      if (!IsFinished(in, run.key) || IsFinished(out, run.key)) continue;
      const fs::path final_dir = FinishedRunDir(out, run.key);
      const fs::path tmp = final_dir.string() + ".tmp-" + std::to_string(::getpid());
      fs::remove_all(tmp);
      LinkTree(FinishedRunDir(in, run.key), tmp);
      if (::rename(tmp.c_str(), final_dir.c_str()) != 0) fs::remove_all(tmp);
    }
  }
  SyncPath(RunsDir(out));
  MergeResult result;
  result.runs_total = manifest.runs.size();
  result.runs_found = WriteSweepCsv(out, manifest);
  return result;
}

}  // namespace roughscan::app
