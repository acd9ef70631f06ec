// The on-disk layout of a sweep directory, and the table built from it.
//
//   DIR/sweep.json              manifest: the sweep's full run list and fingerprint
//   DIR/runs/<key>/             one finished run: report.json, series.csv, run.log,
//                               sweep_run.json (parameters, seed, exit code, timings)
//   DIR/runs/<key>.tmp-<pid>/   a run in progress (never read; removed on resume)
//   DIR/failed/<key>/           the last failed attempt of a run, for inspection
//   DIR/sweep.csv               one row per finished run, in canonical order
//
// Every file a reader trusts appears by an atomic rename: a run directory is renamed into
// place only after its files are complete and synced, the manifest and sweep.csv are written
// to a temporary file and renamed. A sweep killed at any moment leaves either a finished
// run or a .tmp directory, never a half-written file under a final name.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "app/sweep.hpp"

namespace roughscan::app {

// The manifest of a sweep directory (DIR/sweep.json).
struct SweepManifest {
  std::string name;
  std::string fingerprint;  // Hex16(SweepFingerprint(...))
  std::string sweep_file;
  std::string base;
  std::vector<std::string> axes;   // axis keys, in axis order
  std::vector<SetOverride> fixed;  // the sweep's `set`
  std::vector<SweepRun> runs;      // the full canonical run list (all shards)
};

SweepManifest MakeManifest(const SweepSpec& spec, const std::vector<SweepRun>& runs);

// Reads DIR/sweep.json; throws InputError naming the file when it is missing or malformed.
SweepManifest ReadManifest(const std::filesystem::path& dir);

// Writes DIR/sweep.json atomically (shards sharing a directory write identical bytes).
void WriteManifest(const std::filesystem::path& dir, const SweepManifest& manifest);

// Paths inside a sweep directory.
std::filesystem::path RunsDir(const std::filesystem::path& dir);
std::filesystem::path FinishedRunDir(const std::filesystem::path& dir, const std::string& key);

// True when DIR/runs/<key> is a finished run (the directory exists under its final name).
bool IsFinished(const std::filesystem::path& dir, const std::string& key);

// A CSV table: header and rows of cells (already formatted).
struct SweepTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};

// One row per finished run of the manifest, in canonical (manifest) order. Columns: one per
// axis (its key), `seed`, `run` (the key), then every scalar score of report.json as a
// dotted path (lists over `scales_m` become one column per scale, "NAME.100mm"; other
// numeric lists "NAME.0", "NAME.1", ...; booleans 0/1; strings and the scenario echo under
// `config` are left out), in order of
// first appearance; then the timing columns: the report's `timing.*`, and the sweep's
// `timing.run_wall_s`, `timing.run_cpu_s` (wall and CPU time of the run's process). A
// score a run lacks is an empty cell.
SweepTable BuildTable(const std::filesystem::path& dir, const SweepManifest& manifest);

// True for columns that hold timings (they differ between otherwise identical runs).
bool IsTimingColumn(const std::string& column);

// RFC 4180 CSV text of a table (cells with ',', '"' or newlines are quoted).
std::string ToCsv(const SweepTable& table);

// Parses CSV text written by ToCsv (used by tests and merge checks).
SweepTable ParseCsv(const std::string& text);

// Writes `text` to `path` atomically: a temporary file in the same folder, fsync, rename.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& text);

// Builds the table of DIR and writes DIR/sweep.csv atomically; returns the row count.
std::size_t WriteSweepCsv(const std::filesystem::path& dir, const SweepManifest& manifest);

// `roughscan sweep merge`: joins the finished runs of several directories of one sweep
// (same fingerprint, else InputError naming the directory) into `out`: each run is linked
// (hard link, or copied across file systems) into out/runs/<key> through a .tmp directory
// and a rename; a run present in several inputs is taken once. Writes out/sweep.json and
// out/sweep.csv.
struct MergeResult {
  std::size_t runs_total = 0;  // runs in the sweep
  std::size_t runs_found = 0;  // finished runs in out after the merge
};
MergeResult MergeSweeps(const std::vector<std::filesystem::path>& inputs,
                        const std::filesystem::path& out);

}  // namespace roughscan::app
