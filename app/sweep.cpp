#include "app/sweep.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "app/verbs.hpp"
#include "core/base/choice.hpp"

namespace roughscan::app {
namespace {

// axes.KEY.scale of a range: evenly spaced or geometric values.
enum class AxisScale { kLinear, kLog };
constexpr core::ChoiceTable<AxisScale, 2> kAxisScaleNames{
    {{AxisScale::kLinear, "linear"}, {AxisScale::kLog, "log"}}};
constexpr const auto& ChoiceNames(AxisScale) { return kAxisScaleNames; }

constexpr const char* kTopKeys = "base, name, seeds, set, random_seed, axes";

// "FILE:LINE:COL" of a node (yaml-cpp marks are 0-based).
std::string Where(const std::filesystem::path& file, const YAML::Mark& mark) {
  if (mark.line < 0) return file.string();
  return file.string() + ":" + std::to_string(mark.line + 1) + ":" +
         std::to_string(mark.column + 1);
}

[[noreturn]] void Fail(const std::filesystem::path& file, const YAML::Node& node,
                       const std::string& key, const std::string& message) {
  throw InputError(Where(file, node.Mark()) + ": key '" + key + "' " + message);
}

// A number with 12 significant digits: enough for any physical parameter, and short
// enough that 0.1 + 0.2 prints as 0.3 so keys and CSV cells stay readable.
std::string FormatNumber(double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.12g", value);
  return buf;
}

// Parses a whole-string double; false on any trailing text.
bool ParseDouble(const std::string& text, double& out) {
  const char* first = text.data();
  const char* last = first + text.size();
  while (first < last && *first == ' ') ++first;
  if (first < last && *first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last && std::isfinite(out);
}

bool ParseUint(const std::string& text, std::uint64_t& out) {
  const char* first = text.data();
  const char* last = first + text.size();
  auto [ptr, ec] = std::from_chars(first, last, out);
  return ec == std::errc() && ptr == last && !text.empty();
}

double NumberField(const std::filesystem::path& file, const YAML::Node& map,
                   const std::string& field, const std::string& key) {
  const YAML::Node node = map[field];
  if (!node) Fail(file, map, key, "needs '" + field + "'");
  double value = 0;
  if (!node.IsScalar() || !ParseDouble(node.Scalar(), value)) {
    Fail(file, node, key + "." + field,
         "must be a number, got '" +
             (node.IsScalar() ? node.Scalar()
                              : std::string("a ") + (node.IsMap() ? "map" : "list")) +
             "'");
  }
  return value;
}

// A value for `--set`: a scalar as written, or a flat list as "[a, b, c]".
std::string ValueText(const std::filesystem::path& file, const YAML::Node& node,
                      const std::string& key) {
  if (node.IsScalar()) {
    const std::string& s = node.Scalar();
    if (s.find_first_of("\n\r") != std::string::npos) Fail(file, node, key, "value spans lines");
    return s;
  }
  if (node.IsSequence()) {
    std::string out = "[";
    for (std::size_t i = 0; i < node.size(); ++i) {
      if (!node[i].IsScalar())
        Fail(file, node[i], key, "list values must be flat lists of scalars");
      if (i) out += ", ";
      out += node[i].Scalar();
    }
    return out + "]";
  }
  Fail(file, node, key, "must be a scalar or a list of scalars");
}

// Scenario keys are dotted identifiers; anything else cannot be a `--set` path.
void CheckKeyName(const std::filesystem::path& file, const YAML::Node& node,
                  const std::string& key) {
  const bool ok = !key.empty() && key.front() != '.' && key.back() != '.' &&
                  key.find("..") == std::string::npos &&
                  std::all_of(key.begin(), key.end(), [](char c) {
                    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
                  });
  if (!ok) Fail(file, node, key, "is not a scenario path (dotted names of letters, digits, '_')");
}

// Runs the app's schema check on the base with `overrides`, re-throwing with the sweep
// file's position of the value at fault.
void CheckOverrides(const OverrideCheck& check, const std::filesystem::path& file,
                    const YAML::Mark& mark, const std::string& where_key, const std::string& value,
                    const std::filesystem::path& base, const std::vector<SetOverride>& overrides) {
  if (!check) return;
  try {
    check(base, overrides);
  } catch (const std::exception& e) {
    throw InputError(Where(file, mark) + ": key '" + where_key + "' value '" + value +
                     "': " + e.what());
  }
}

// Flattens `set:` (nested maps allowed) into dotted overrides.
void FlattenSet(const std::filesystem::path& file, const YAML::Node& node,
                const std::string& prefix, std::vector<SetOverride>& out,
                std::vector<YAML::Mark>& marks) {
  for (const auto& kv : node) {
    const std::string name = kv.first.Scalar();
    const std::string key = prefix.empty() ? name : prefix + "." + name;
    if (kv.second.IsMap()) {
      FlattenSet(file, kv.second, key, out, marks);
      continue;
    }
    CheckKeyName(file, kv.first, key);
    out.emplace_back(key, ValueText(file, kv.second, "set." + key));
    marks.push_back(kv.second.Mark());
  }
}

// Seeds a stream from the sweep's random_seed and the axis key (SplitMix64 finaliser of
// the FNV hash), so adding an axis does not change the samples of the others.
std::uint64_t StreamSeed(std::uint64_t random_seed, const std::string& key) {
  std::uint64_t z = random_seed ^ Fnv1a64(key);
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// One axis from its YAML value.
SweepAxis ParseAxis(const std::filesystem::path& file, const YAML::Node& key_node,
                    const YAML::Node& node, std::uint64_t random_seed, std::size_t& random_n) {
  SweepAxis axis;
  axis.key = key_node.Scalar();
  axis.line = key_node.Mark().line + 1;
  const std::string where = "axes." + axis.key;
  CheckKeyName(file, key_node, axis.key);
  if (node.IsSequence()) {
    if (node.size() == 0) Fail(file, node, where, "has an empty list of values");
    for (std::size_t i = 0; i < node.size(); ++i) {
      axis.values.push_back(ValueText(file, node[i], where));
    }
  } else if (node.IsMap() && node["together"]) {
    // A paired list: {together: NAME, values: [...]}.
    for (const auto& kv : node) {
      const std::string f = kv.first.Scalar();
      if (f != "together" && f != "values") {
        Fail(file, kv.first, where + "." + f, "is unknown; allowed with 'together': values");
      }
    }
    const YAML::Node name = node["together"];
    if (!name.IsScalar() || name.Scalar().empty()) {
      Fail(file, name, where + ".together", "must be a group name");
    }
    axis.together = name.Scalar();
    const YAML::Node values = node["values"];
    if (!values) Fail(file, node, where, "with 'together' needs 'values' (a list)");
    if (!values.IsSequence() || values.size() == 0) {
      Fail(file, values, where + ".values", "must be a non-empty list");
    }
    for (std::size_t i = 0; i < values.size(); ++i) {
      axis.values.push_back(ValueText(file, values[i], where));
    }
  } else if (node.IsMap()) {
    std::set<std::string> allowed = {"from", "to", "steps", "scale", "random", "together"};
    for (const auto& kv : node) {
      if (!allowed.count(kv.first.Scalar())) {
        Fail(file, kv.first, where + "." + kv.first.Scalar(),
             "is unknown; allowed: from, to, steps, scale (range), random, from, to, scale "
             "(samples) or together, values (paired)");
      }
    }
    const double from = NumberField(file, node, "from", where);
    const double to = NumberField(file, node, "to", where);
    bool log_scale = false;
    if (node["scale"]) {
      const std::string scale = node["scale"].Scalar();
      const auto parsed = core::ParseChoice<AxisScale>(scale);
      if (!parsed) Fail(file, node["scale"], where + ".scale", core::ChoiceError<AxisScale>(scale));
      log_scale = *parsed == AxisScale::kLog;
      if (log_scale && (from <= 0 || to <= 0)) {
        Fail(file, node, where, "with scale: log needs from > 0 and to > 0");
      }
    }
    const bool random = static_cast<bool>(node["random"]);
    if (random && node["steps"]) Fail(file, node, where, "has both 'random' and 'steps'");
    const std::string count_field = random ? "random" : "steps";
    const YAML::Node count_node = node[count_field];
    if (!count_node) Fail(file, node, where, "needs 'steps' (a range) or 'random' (samples)");
    std::uint64_t count = 0;
    if (!count_node.IsScalar() || !ParseUint(count_node.Scalar(), count) || count < 1 ||
        count > 100000) {
      Fail(file, count_node, where + "." + count_field,
           "must be an integer in [1, 100000], got '" +
               (count_node.IsScalar() ? count_node.Scalar() : std::string("?")) + "'");
    }
    if (!random && count == 1 && from != to) {
      Fail(file, count_node, where + ".steps", "must be >= 2 when from != to, got 1");
    }
    // Range: v_i = from + i (to - from) / (steps - 1), or geometric with scale: log.
    // Random: u uniform in [0, 1) from the top 53 bits of a 64-bit draw (portable, unlike
    // std::uniform_real_distribution), v = from + u (to - from), or log-uniform.
    std::mt19937_64 rng(StreamSeed(random_seed, axis.key));
    for (std::uint64_t i = 0; i < count; ++i) {
      double t = 0;
      if (random) {
        t = static_cast<double>(rng() >> 11) * 0x1.0p-53;
      } else if (count > 1) {
        t = static_cast<double>(i) / static_cast<double>(count - 1);
      }
      const double v = log_scale ? std::exp(std::log(from) + t * (std::log(to) - std::log(from)))
                                 : from + t * (to - from);
      axis.values.push_back(FormatNumber(i + 1 == count && !random && count > 1 ? to : v));
    }
    if (random) {
      axis.random = true;
      if (random_n != 0 && random_n != count) {
        Fail(file, count_node, where + ".random",
             "must equal the other random axes' sample count " + std::to_string(random_n) +
                 " (random axes are sampled jointly), got " + std::to_string(count));
      }
      random_n = count;
    }
  } else {
    Fail(file, node, where,
         "must be a list, {from, to, steps}, {random: N, from, to} or {together: NAME, values}");
  }
  if (!axis.random && axis.together.empty()) {
    std::set<std::string> seen;
    for (const auto& v : axis.values) {
      if (!seen.insert(v).second) Fail(file, node, where, "repeats the value '" + v + "'");
    }
  }
  return axis;
}

}  // namespace

std::uint64_t Fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string Hex16(std::uint64_t value) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(value));
  return buf;
}

SweepSpec LoadSweep(const std::filesystem::path& file, const OverrideCheck& check) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open sweep file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseSweep(text.str(), file, check);
}

SweepSpec ParseSweep(const std::string& text, const std::filesystem::path& file,
                     const OverrideCheck& check) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(Where(file, e.mark) + ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap()) {
    throw InputError(file.string() + ": a sweep file is a map with keys " + kTopKeys);
  }
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    if (k != "base" && k != "name" && k != "seeds" && k != "set" && k != "random_seed" &&
        k != "axes") {
      Fail(file, kv.first, k, std::string("is unknown; allowed: ") + kTopKeys);
    }
  }
  SweepSpec spec;
  spec.file = file;

  // base: a scenario path relative to the sweep file's folder.
  const YAML::Node base = root["base"];
  if (!base) Fail(file, root, "base", "is missing (the scenario the axes modify)");
  if (!base.IsScalar() || base.Scalar().empty()) Fail(file, base, "base", "must be a path");
  const std::filesystem::path base_path(base.Scalar());
  spec.base = base_path.is_absolute() ? base_path : file.parent_path() / base_path;
  spec.base = spec.base.lexically_normal();
  if (!std::filesystem::is_regular_file(spec.base)) {
    Fail(file, base, "base", "names '" + spec.base.string() + "', which is not a file");
  }

  spec.name = file.stem().string();
  if (const YAML::Node name = root["name"]) {
    if (!name.IsScalar()) Fail(file, name, "name", "must be a string");
    spec.name = name.Scalar();
  }

  if (const YAML::Node rs = root["random_seed"]) {
    if (!rs.IsScalar() || !ParseUint(rs.Scalar(), spec.random_seed)) {
      Fail(file, rs, "random_seed", "must be a non-negative integer");
    }
  }

  // seeds: every parameter point runs once per seed.
  const YAML::Node seeds = root["seeds"];
  if (!seeds) Fail(file, root, "seeds", "is missing (a list of run seeds, e.g. [1])");
  if (!seeds.IsSequence() || seeds.size() == 0) {
    Fail(file, seeds, "seeds", "must be a non-empty list of non-negative integers");
  }
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    std::uint64_t s = 0;
    if (!seeds[i].IsScalar() || !ParseUint(seeds[i].Scalar(), s)) {
      Fail(file, seeds[i], "seeds",
           "must hold non-negative integers, got '" +
               (seeds[i].IsScalar() ? seeds[i].Scalar() : std::string("?")) + "'");
    }
    if (std::find(spec.seeds.begin(), spec.seeds.end(), s) != spec.seeds.end()) {
      Fail(file, seeds[i], "seeds", "repeats the seed " + std::to_string(s));
    }
    spec.seeds.push_back(s);
  }

  // set: fixed overrides for every run.
  std::vector<YAML::Mark> set_marks;
  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap()) Fail(file, set, "set", "must be a map from scenario path to value");
    FlattenSet(file, set, "", spec.fixed, set_marks);
  }

  // axes: a map from a --set path to its values (document order is axis order).
  const YAML::Node axes = root["axes"];
  if (!axes) Fail(file, root, "axes", "is missing (a map from scenario path to values)");
  if (!axes.IsMap() || axes.size() == 0) {
    Fail(file, axes, "axes", "must be a non-empty map from scenario path to values");
  }
  std::size_t random_n = 0;
  for (const auto& kv : axes) {
    const std::string key = kv.first.Scalar();
    for (const auto& a : spec.axes) {
      if (a.key == key) Fail(file, kv.first, "axes." + key, "appears twice");
    }
    for (const auto& f : spec.fixed) {
      if (f.first == key) Fail(file, kv.first, "axes." + key, "is also fixed under 'set'");
    }
    spec.axes.push_back(ParseAxis(file, kv.first, kv.second, spec.random_seed, random_n));
    const SweepAxis& added = spec.axes.back();
    if (added.together.empty()) continue;
    // A paired group: every axis as long as its first; checked when each joins.
    const SweepAxis* first = nullptr;
    for (const SweepAxis& other : spec.axes) {
      if (other.together == added.together) {
        first = &other;
        break;
      }
    }
    if (first != &added && first->values.size() != added.values.size()) {
      Fail(file, kv.second["values"], "axes." + key + ".values",
           "must have as many values as '" + first->key + "' of group '" + added.together +
               "' (" + std::to_string(first->values.size()) + "), got " +
               std::to_string(added.values.size()));
    }
  }
  // No two points of a paired group may be equal (they would be the same runs).
  std::set<std::string> groups;
  for (const SweepAxis& axis : spec.axes) {
    if (!axis.together.empty()) groups.insert(axis.together);
  }
  for (const std::string& group : groups) {
    std::set<std::string> points;
    std::size_t n = 0;
    int line = 0;
    for (const SweepAxis& axis : spec.axes) {
      if (axis.together != group) continue;
      n = axis.values.size();
      if (line == 0) line = axis.line;
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::string point;
      for (const SweepAxis& axis : spec.axes) {
        if (axis.together == group) point += axis.key + "=" + axis.values[i] + ", ";
      }
      if (!points.insert(point).second) {
        throw InputError(file.string() + ":" + std::to_string(line) + ": group '" + group +
                         "' repeats the point " + point.substr(0, point.size() - 2) +
                         " (values " + std::to_string(i + 1) + " of its axes)");
      }
    }
  }
  // The base with the fixed overrides, then with each axis value on top.
  for (std::size_t i = 0; i < spec.fixed.size(); ++i) {
    const std::vector<SetOverride> upto(spec.fixed.begin(), spec.fixed.begin() + i + 1);
    CheckOverrides(check, file, set_marks[i], "set." + spec.fixed[i].first, spec.fixed[i].second,
                   spec.base, upto);
  }
  std::size_t a = 0;
  for (const auto& kv : axes) {
    const SweepAxis& axis = spec.axes[a++];
    for (const auto& v : axis.values) {
      std::vector<SetOverride> overrides = spec.fixed;
      overrides.emplace_back(axis.key, v);
      CheckOverrides(check, file, kv.second.Mark(), "axes." + axis.key, v, spec.base, overrides);
    }
  }
  return spec;
}

std::string RunKey(const std::vector<SetOverride>& params, std::uint64_t seed) {
  // Canonical text: one "key=value" line per parameter, then the seed.
  std::string canonical;
  std::string slug;
  for (const auto& [key, value] : params) {
    canonical += key + "=" + value + "\n";
    const std::size_t dot = key.rfind('.');
    std::string part = (dot == std::string::npos ? key : key.substr(dot + 1)) + "-" + value;
    for (char& c : part) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_' &&
          c != '+') {
        c = '_';
      }
    }
    if (!slug.empty()) slug += "__";
    slug += part;
  }
  canonical += "seed=" + std::to_string(seed) + "\n";
  if (!slug.empty()) slug += "__";
  slug += "seed-" + std::to_string(seed);
  if (slug.size() > 80) slug.resize(80);
  return slug + "-" + Hex16(Fnv1a64(canonical));
}

std::vector<SweepRun> ExpandRuns(const SweepSpec& spec) {
  // Grid dimensions: one per ordinary axis, one for the joint random group and one per
  // paired (`together`) group, each placed where its first axis is. Each dimension lists, per point, the value index it gives
  // to each of its axes.
  struct Dim {
    std::vector<std::size_t> axes;
    std::size_t size = 0;
  };
  std::vector<Dim> dims;
  std::vector<std::string> dim_group;  // "" for an ordinary axis, "\x01" for the random group
  for (std::size_t a = 0; a < spec.axes.size(); ++a) {
    const SweepAxis& axis = spec.axes[a];
    const std::string group = axis.random ? std::string("\x01") : axis.together;
    if (!group.empty()) {
      const auto it = std::find(dim_group.begin(), dim_group.end(), group);
      if (it != dim_group.end()) {
        dims[static_cast<std::size_t>(it - dim_group.begin())].axes.push_back(a);
        continue;
      }
    }
    dim_group.push_back(group);
    dims.push_back({{a}, axis.values.size()});
  }
  std::size_t points = 1;
  for (const Dim& d : dims) points *= d.size;

  std::vector<SweepRun> runs;
  runs.reserve(points * spec.seeds.size());
  std::vector<std::size_t> counter(dims.size(), 0);
  for (std::size_t p = 0; p < points; ++p) {
    // Mixed-radix decode of p, last dimension fastest.
    std::size_t rest = p;
    for (std::size_t d = dims.size(); d-- > 0;) {
      counter[d] = rest % dims[d].size;
      rest /= dims[d].size;
    }
    std::vector<SetOverride> params(spec.axes.size());
    for (std::size_t d = 0; d < dims.size(); ++d) {
      for (std::size_t a : dims[d].axes) {
        params[a] = {spec.axes[a].key, spec.axes[a].values[counter[d]]};
      }
    }
    for (std::uint64_t seed : spec.seeds) {
      SweepRun run;
      run.index = runs.size();
      run.params = params;
      run.seed = seed;
      run.key = RunKey(params, seed);
      runs.push_back(std::move(run));
    }
  }
  return runs;
}

std::uint64_t SweepFingerprint(const SweepSpec& spec, const std::vector<SweepRun>& runs) {
  std::string text = "base=" + spec.base.filename().string() + "\n";
  for (const auto& [key, value] : spec.fixed) text += "set " + key + "=" + value + "\n";
  for (const SweepRun& run : runs) text += run.key + "\n";
  return Fnv1a64(text);
}

Shard ParseShard(const std::string& text) {
  const std::size_t slash = text.find('/');
  std::uint64_t k = 0;
  std::uint64_t n = 0;
  if (slash == std::string::npos || !ParseUint(text.substr(0, slash), k) ||
      !ParseUint(text.substr(slash + 1), n)) {
    throw InputError("--shard '" + text + "': expected K/N with integers 0 <= K < N");
  }
  if (n < 1 || n > 100000 || k >= n) {
    throw InputError("--shard '" + text + "': need 0 <= K < N <= 100000");
  }
  return {static_cast<int>(k), static_cast<int>(n)};
}

std::vector<SweepRun> SelectShard(const std::vector<SweepRun>& runs, const Shard& shard) {
  std::vector<SweepRun> out;
  for (const SweepRun& run : runs) {
    if (run.index % static_cast<std::size_t>(shard.count) ==
        static_cast<std::size_t>(shard.index)) {
      out.push_back(run);
    }
  }
  return out;
}

}  // namespace roughscan::app
