// A parameter sweep (docs/design.md §7): a base scenario, axes over `--set` paths and a list of
// seeds, expanded into a canonical, deterministic list of runs.
//
//   base: ../quickstart.yaml          # scenario path, relative to this file
//   name: laser_power                 # optional; defaults to the file's stem
//   seeds: [1, 2, 3]                  # every parameter point is run once per seed
//   set: {frames: 30}                 # optional: fixed overrides for every run
//   random_seed: 7                    # optional: seeds the random axes (default 0)
//   axes:
//     sensor.laser.power_mw: {from: 0.5, to: 50, steps: 7, scale: log}
//     lighting.sun.irradiance_w_m2: [0, 500, 1000]
//     platform.jitter.vertical_std_m: {random: 8, from: 0, to: 0.004}
//     terrain.regions.0.layout_seed: {together: layout, values: [301, 302, 303]}
//     terrain.regions.0.min_bend_radius_m: {together: layout, values: [1, 3, 1]}
//
// Axes form a grid (Cartesian product, first axis slowest, seeds fastest). Random axes
// are sampled jointly: all of them must have the same N and together contribute one grid
// dimension of N points, uniform in the box [from, to] of each (log-uniform with
// `scale: log`), drawn from a stream seeded by `random_seed` and the axis key. Axes with
// the same `together` name are paired the same way: they must list the same number of
// values, the i-th values of all of them make the group's i-th point (one dimension, placed
// where the group's first axis is), a value may repeat within one axis but no two points
// of the group may be equal.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace roughscan::app {

// A `--set` override: dotted scenario path and the value as it is passed on the command
// line (the YAML scalar as written, or a number formatted with 12 significant digits).
using SetOverride = std::pair<std::string, std::string>;

// One axis: a scenario key and the values it takes, in order.
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
  bool random = false;  // part of the jointly sampled random group
  std::string together;  // name of its paired group (`{together: NAME, values: [...]}`), or ""
  int line = 0;         // 1-based line in the sweep file, for messages
};

struct SweepSpec {
  std::filesystem::path file;  // the sweep file as given
  std::filesystem::path base;  // the base scenario, resolved against file's folder
  std::string name;
  std::vector<SetOverride> fixed;  // `set`: applied to every run, before the axes
  std::vector<SweepAxis> axes;
  std::vector<std::uint64_t> seeds;
  std::uint64_t random_seed = 0;
};

// Loads `base` with `overrides` applied and validates it; throws (with the reason) when a
// key is unknown or a value invalid. Supplied by the app, which knows the scenario schema.
using OverrideCheck = std::function<void(const std::filesystem::path& base,
                                         const std::vector<SetOverride>& overrides)>;

// Reads and validates a sweep file. Every fault throws InputError with one line
// "FILE:LINE:COL: key 'K' ..." naming the key at fault. When `check` is set the base with
// the fixed overrides, and with each value of each axis on top, is validated with it.
SweepSpec LoadSweep(const std::filesystem::path& file, const OverrideCheck& check = {});

// Same, from text; `file` is used for messages and to resolve `base`.
SweepSpec ParseSweep(const std::string& text, const std::filesystem::path& file,
                     const OverrideCheck& check = {});

// One run of a sweep: its position in the canonical order, the axis values (in axis order)
// and the seed. `key` names its result directory.
struct SweepRun {
  std::size_t index = 0;
  std::vector<SetOverride> params;
  std::uint64_t seed = 0;
  std::string key;
};

// The canonical run list: grid over the axes (first axis slowest), seeds innermost.
std::vector<SweepRun> ExpandRuns(const SweepSpec& spec);

// A stable, file-system-safe name for a parameter point and seed: a readable slug of the
// values (truncated) followed by 16 hex digits of a 64-bit FNV-1a hash of the canonical
// text "key=value\n...seed=S\n". Equal parameters and seed give the same key on every
// machine; any change of a key, value or seed changes the hash.
std::string RunKey(const std::vector<SetOverride>& params, std::uint64_t seed);

// A hash of everything that defines the sweep's results: base scenario path (as written),
// fixed overrides and the run list. Shards and merges check they belong to one sweep.
std::uint64_t SweepFingerprint(const SweepSpec& spec, const std::vector<SweepRun>& runs);

// `--shard K/N`: the K-th of N parts, 0 <= K < N (K is a Slurm array index).
struct Shard {
  int index = 0;
  int count = 1;
};

// Parses "K/N"; throws InputError naming the text when malformed or out of range.
Shard ParseShard(const std::string& text);

// The runs of one shard: run i belongs to shard i mod N (round robin over the canonical
// order, so every shard gets a similar mix of parameters). Order is kept.
std::vector<SweepRun> SelectShard(const std::vector<SweepRun>& runs, const Shard& shard);

// 64-bit FNV-1a of a byte string.
std::uint64_t Fnv1a64(const std::string& bytes);

// "%016x" of a 64-bit value.
std::string Hex16(std::uint64_t value);

}  // namespace roughscan::app
