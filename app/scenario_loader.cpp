#include "app/scenario_loader.hpp"
#include "app/scenario_layout.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "app/did_you_mean.hpp"
#include "app/verbs.hpp"
#include "core/base/choice.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;

template <class T>
struct IsStdArray : std::false_type {};
template <std::size_t N>
struct IsStdArray<std::array<double, N>> : std::true_type {};

// The closest of `names` (lower case, as keys and choices are) to a misspelled `name`,
// ignoring case (app/did_you_mean.hpp); empty when none is close.
std::string ClosestName(std::string_view written, const std::vector<std::string>& names) {
  std::string name(written);
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ClosestMatch(name, names);
}

std::string Join(const std::vector<std::string>& items, std::string_view sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += sep;
    out += items[i];
  }
  return out;
}

// A short rendering of a YAML node for messages: the scalar, or its kind.
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Null:
      return "nothing (null)";
    default:
      return "nothing";
  }
}

// Keys that have moved: a scenario still using one is refused with a line naming the new
// key (not "unknown key"), so an old file is fixed in one edit. Issue 14 gave the simulated
// and the real camera one exposure loop under `sensor.camera.exposure_control`.
struct MovedKey {
  std::string_view old_key;
  std::string_view new_key;
  std::string_view note;  // what else changed, or empty
};
constexpr MovedKey kMovedKeys[] = {
    {"sensor.camera.auto_exposure", "sensor.camera.exposure_control.enabled", ""},
    {"sensor.camera.ae_target", "sensor.camera.exposure_control.target", ""},
    {"sensor.camera.max_exposure_s", "sensor.camera.exposure_control.max_exposure_s", ""},
    {"sensor.camera.max_gain", "sensor.camera.exposure_control.max_gain", ""},
    {"hardware.camera.auto_exposure", "sensor.camera.exposure_control",
     "target_level is now target, and deadband is relative to the target"},
    {"hardware.camera.exposure_s", "sensor.camera.exposure_s", ""},
    {"hardware.camera.gain", "sensor.camera.gain", ""},
};

const MovedKey* FindMovedKey(const std::string& dotted) {
  for (const MovedKey& m : kMovedKeys)
    if (m.old_key == dotted) return &m;
  return nullptr;
}

// State shared by all readers of one load: overrides (for locations and path bases) and
// the source map being filled.
struct LoadContext {
  ScenarioSource* source = nullptr;
  std::string file_label;                          // file name used in messages
  std::vector<const ScenarioOverride*> overrides;  // applied to the document

  // The override that wrote `key` (the key itself or an enclosing one), if any.
  const ScenarioOverride* OverrideOf(const std::string& key) const {
    const ScenarioOverride* found = nullptr;
    for (const auto* o : overrides)
      if (key == o->key || key.rfind(o->key + ".", 0) == 0) found = o;
    return found;
  }

  // The last override written inside `key` ("sensor.laser.power_mw" inside "sensor").
  const ScenarioOverride* OverrideInside(const std::string& key) const {
    const ScenarioOverride* found = nullptr;
    for (const auto* o : overrides)
      if (o->key.rfind(key + ".", 0) == 0) found = o;
    return found;
  }

  // Where `key` was written: the override that set it or one around it; else, for a key
  // that is not in the file (no mark: an override created it, e.g. a misspelt section
  // `--set sensr.laser.power_mw=1`) or a value that an override edited inside (an item of
  // a list, `--set processing.scales_m.0=0.5`), that override; else the file's line.
  void Record(const std::string& key, const YAML::Mark& mark, bool value = false) {
    ScenarioSource::Location loc;
    const ScenarioOverride* o = OverrideOf(key);
    if (!o && (mark.line < 0 || value)) o = OverrideInside(key);
    if (o) {
      loc.origin = o->origin;
    } else {
      loc.origin = file_label;
      if (mark.line >= 0) {
        loc.line = mark.line + 1;
        loc.column = mark.column + 1;
      }
    }
    source->locations[key] = loc;
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& reason) const {
    throw InputError(source->Where(key) + ": key '" + key + "' " + reason);
  }
};

// Reads one map of the document into a struct through its VisitFields; collects the keys
// the struct allows so that anything else in the map is reported as unknown.
class Reader {
 public:
  Reader(LoadContext& ctx, YAML::Node node, std::string prefix)
      : ctx_(ctx), node_(std::move(node)), prefix_(std::move(prefix)) {}

  template <class T>
  void Field(std::string_view key, T& value, const core::FieldSpec& spec) {
    allowed_.emplace_back(key);
    const YAML::Node child = Child(key);
    if (!child) return;
    const std::string dotted = Dotted(key);
    ctx_.Record(dotted, child.Mark(), /*value=*/true);
    Read(dotted, child, value, spec);
  }

  template <class S>
  void Section(std::string_view key, S& sub, std::string_view /*doc*/) {
    allowed_.emplace_back(key);
    const std::string dotted = Dotted(key);
    YAML::Node child = Child(key);
    if (child) {
      ctx_.Record(dotted, KeyMark(key));
      if (!child.IsMap() && !child.IsNull()) {
        ctx_.Record(dotted, child.Mark());
        ctx_.Fail(dotted, "must be a map of keys, got " + Describe(child));
      }
    }
    ReadStruct(dotted, child && child.IsMap() ? child : YAML::Node(), sub);
  }

  template <class S>
  void List(std::string_view key, std::vector<S>& items, std::string_view /*doc*/) {
    allowed_.emplace_back(key);
    const YAML::Node child = Child(key);
    if (!child) return;
    const std::string dotted = Dotted(key);
    ctx_.Record(dotted, KeyMark(key));
    if (child.IsNull()) {
      items.clear();
      return;
    }
    if (!child.IsSequence()) ctx_.Fail(dotted, "must be a list of maps, got " + Describe(child));
    items.clear();
    for (std::size_t i = 0; i < child.size(); ++i) {
      const YAML::Node element = child[i];
      const std::string item_key = dotted + "." + std::to_string(i);
      ctx_.Record(item_key, element.Mark());
      if (!element.IsMap()) ctx_.Fail(item_key, "must be a map of keys, got " + Describe(element));
      S item{};
      ReadStruct(item_key, element, item);
      items.push_back(std::move(item));
    }
  }

  // Reads `node` (a map, or undefined for "all defaults") into `s`, rejects unknown and
  // duplicate keys, then runs s.Validate() if the struct has one.
  template <class S>
  void ReadStruct(const std::string& dotted, const YAML::Node& node, S& s) {
    Reader sub(ctx_, node, dotted);
    s.VisitFields(sub);
    sub.CheckKeys();
    if constexpr (requires { s.Validate(); }) {
      try {
        s.Validate();
      } catch (const core::ConfigError& e) {
        // Validate names the full dotted key, or one relative to this struct.
        std::string key = e.key();
        if (!dotted.empty() && key != dotted && key.rfind(dotted + ".", 0) != 0)
          key = dotted + "." + key;
        std::string message = e.what();
        const std::string prefix = "key '" + e.key() + "' ";
        if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
        ctx_.Fail(key, message);
      }
    }
  }

  // Every key in the map must be one the struct visited, and appear once.
  void CheckKeys() const {
    if (!node_ || !node_.IsMap()) return;
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const YAML::Node key_node = it->first;  // a copy: it->first lives in a temporary
      const std::string key = key_node.IsScalar() ? key_node.Scalar() : std::string("?");
      const std::string dotted = Dotted(key);
      if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
        ctx_.Record(dotted, key_node.Mark());
        if (const MovedKey* moved = FindMovedKey(dotted)) {
          std::string reason = "has moved to '";
          reason += moved->new_key;
          reason += '\'';
          if (!moved->note.empty()) reason.append(" (").append(moved->note).append(")");
          ctx_.Fail(dotted, reason);
        }
        std::string message =
            "unknown key '" + dotted + "' (allowed here: " + Join(allowed_, ", ") + ")";
        const std::string best = ClosestName(key, allowed_);
        if (!best.empty()) message += "; did you mean '" + best + "'?";
        throw InputError(ctx_.source->Where(dotted) + ": " + message);
      }
      // Only a file repeats a key (an override replaces it), so the file's line is named
      // even when an override also sets the key.
      if (!seen.insert(key).second) {
        const YAML::Mark mark = key_node.Mark();
        throw InputError(ctx_.file_label + ":" + std::to_string(mark.line + 1) + ":" +
                         std::to_string(mark.column + 1) + ": key '" + dotted +
                         "' appears twice in the same map");
      }
    }
  }

 private:
  std::string Dotted(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
  }

  // Where `key` itself is written in the map (sections are named by their key).
  YAML::Mark KeyMark(std::string_view key) const {
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key) return it->first.Mark();
    return YAML::Mark::null_mark();
  }

  YAML::Node Child(std::string_view key) const {
    if (!node_ || !node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    for (auto it = node_.begin(); it != node_.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
    return YAML::Node(YAML::NodeType::Undefined);
  }

  // A plain (unquoted) scalar, the only kind that may stand for a number or a boolean.
  static bool IsPlainScalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

  double ReadNumber(const std::string& dotted, const YAML::Node& node,
                    const std::string& what) const {
    if (!IsPlainScalar(node)) ctx_.Fail(dotted, "must be " + what + ", got " + Describe(node));
    const std::string& s = node.Scalar();
    if (s == ".inf" || s == "+.inf" || s == ".Inf") return HUGE_VAL;
    if (s == "-.inf" || s == "-.Inf") return -HUGE_VAL;
    if (s == ".nan" || s == ".NaN" || s == "nan" || s == "NaN") return std::nan("");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
      ctx_.Fail(dotted, "must be " + what + ", got '" + s + "'");
    return v;
  }

  void CheckNumber(const std::string& dotted, double v, const core::FieldSpec& spec,
                   const std::string& item = "") const {
    const std::string reason = core::CheckRange(v, spec);
    if (!reason.empty()) ctx_.Fail(dotted, item + reason);
  }

  void CheckItems(const std::string& dotted, std::size_t n, const core::FieldSpec& spec) const {
    if (n < spec.min_items || n > spec.max_items) {
      std::string range = std::to_string(spec.min_items);
      if (spec.max_items != std::numeric_limits<std::size_t>::max())
        range += " to " + std::to_string(spec.max_items);
      else
        range = "at least " + range;
      ctx_.Fail(dotted, "must have " + range + " items, got " + std::to_string(n));
    }
  }

  // Makes a relative path absolute against the file's folder (or the working directory
  // for an override) and requires the file to exist.
  void ResolvePath(const std::string& dotted, std::string& value) const {
    if (value.empty()) return;
    fs::path p(value);
    if (p.is_relative()) {
      const bool from_override = ctx_.OverrideOf(dotted) != nullptr;
      const fs::path base = from_override || ctx_.source->directory.empty()
                                ? fs::current_path()
                                : ctx_.source->directory;
      p = base / p;
    }
    p = p.lexically_normal();
    std::error_code ec;
    if (!fs::exists(p, ec)) ctx_.Fail(dotted, "names a file that does not exist: " + p.string());
    if (fs::is_directory(p, ec)) ctx_.Fail(dotted, "names a folder, not a file: " + p.string());
    value = p.string();
  }

  template <class T>
  void Read(const std::string& dotted, const YAML::Node& node, T& value,
            const core::FieldSpec& spec) const {
    if constexpr (std::is_same_v<T, bool>) {
      const std::string s = IsPlainScalar(node) ? node.Scalar() : std::string();
      if (s == "true" || s == "True" || s == "TRUE")
        value = true;
      else if (s == "false" || s == "False" || s == "FALSE")
        value = false;
      else
        ctx_.Fail(dotted, "must be true or false, got " + Describe(node));
    } else if constexpr (std::is_same_v<T, double>) {
      const double v = ReadNumber(dotted, node, "a number");
      CheckNumber(dotted, v, spec);
      value = v;
    } else if constexpr (std::is_same_v<T, std::uint64_t>) {
      const std::string s = IsPlainScalar(node) ? node.Scalar() : std::string();
      errno = 0;
      char* end = nullptr;
      const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
      if (s.empty() || s[0] == '-' || s[0] == '+' || end != s.c_str() + s.size() || errno == ERANGE)
        ctx_.Fail(dotted, "must be a non-negative integer below 2^64, got " + Describe(node));
      CheckNumber(dotted, static_cast<double>(v), spec);
      value = static_cast<std::uint64_t>(v);
    } else if constexpr (std::is_integral_v<T>) {
      const std::string s = IsPlainScalar(node) ? node.Scalar() : std::string();
      errno = 0;
      char* end = nullptr;
      const long long v = std::strtoll(s.c_str(), &end, 10);
      if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE ||
          v < static_cast<long long>(std::numeric_limits<T>::min()) ||
          v > static_cast<long long>(std::numeric_limits<T>::max()))
        ctx_.Fail(dotted, "must be an integer, got " + Describe(node));
      CheckNumber(dotted, static_cast<double>(v), spec);
      value = static_cast<T>(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      std::string s;
      if (node.IsScalar())
        s = node.Scalar();
      else if (!node.IsNull())
        ctx_.Fail(dotted, "must be a string, got " + Describe(node));
      const std::string reason = core::CheckChoice(s, spec);
      if (!reason.empty()) ctx_.Fail(dotted, reason);
      if (spec.is_path) ResolvePath(dotted, s);
      value = std::move(s);
    } else if constexpr (core::Choice<T>) {
      // A choice: parsed through its name table; a near miss gets a suggestion.
      if (!node.IsScalar()) ctx_.Fail(dotted, "must be a string, got " + Describe(node));
      const std::string& s = node.Scalar();
      const auto parsed = core::ParseChoice<T>(s);
      if (!parsed) {
        std::string message = core::ChoiceError<T>(s);
        const std::string best = ClosestName(s, core::ChoiceSpellings<T>());
        if (!best.empty()) message += "; did you mean '" + best + "'?";
        ctx_.Fail(dotted, message);
      }
      value = *parsed;
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      if (!node.IsSequence()) ctx_.Fail(dotted, "must be a list of numbers, got " + Describe(node));
      CheckItems(dotted, node.size(), spec);
      std::vector<double> v;
      for (std::size_t i = 0; i < node.size(); ++i) {
        const std::string item = "item " + std::to_string(i) + " ";
        const double x =
            ReadNumber(dotted, node[i], "a list of numbers (item " + std::to_string(i) + ")");
        CheckNumber(dotted, x, spec, item);
        v.push_back(x);
      }
      value = std::move(v);
    } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
      if (!node.IsSequence()) ctx_.Fail(dotted, "must be a list of strings, got " + Describe(node));
      CheckItems(dotted, node.size(), spec);
      std::vector<std::string> v;
      for (std::size_t i = 0; i < node.size(); ++i) {
        if (!node[i].IsScalar())
          ctx_.Fail(dotted,
                    "item " + std::to_string(i) + " must be a string, got " + Describe(node[i]));
        const std::string reason = core::CheckChoice(node[i].Scalar(), spec);
        if (!reason.empty()) ctx_.Fail(dotted, "item " + std::to_string(i) + " " + reason);
        v.push_back(node[i].Scalar());
      }
      value = std::move(v);
    } else if constexpr (IsStdArray<T>::value) {
      constexpr std::size_t n = std::tuple_size_v<T>;
      if (!node.IsSequence() || node.size() != n)
        ctx_.Fail(dotted, "must be a list of " + std::to_string(n) + " numbers, got " +
                              (node.IsSequence() ? std::to_string(node.size()) + " items"
                                                 : Describe(node)));
      for (std::size_t i = 0; i < n; ++i) {
        const double x =
            ReadNumber(dotted, node[i], "a list of numbers (item " + std::to_string(i) + ")");
        CheckNumber(dotted, x, spec, "item " + std::to_string(i) + " ");
        value[i] = x;
      }
    } else {
      static_assert(sizeof(T) == 0, "unsupported scenario field type");
    }
  }

  LoadContext& ctx_;
  YAML::Node node_;
  std::string prefix_;
  std::vector<std::string> allowed_;
};

std::vector<std::string> SplitDotted(const std::string& key) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(key);
  while (std::getline(in, part, '.')) parts.push_back(part);
  if (!key.empty() && key.back() == '.') parts.emplace_back();
  return parts;
}

// Writes one override into the document tree: walks (and creates) maps along the dotted
// path, indexes lists by number, and replaces the value at the end.
void ApplyOverride(YAML::Node& root, const ScenarioOverride& o) {
  const auto fail = [&](const std::string& reason) -> void {
    throw InputError(o.origin + ": " + reason);
  };
  const std::vector<std::string> parts = SplitDotted(o.key);
  if (parts.empty() ||
      std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); }))
    fail("key '" + o.key + "' is not a dotted path like 'sensor.laser.power_mw'");
  YAML::Node value;
  try {
    value = o.literal ? YAML::Node(o.value) : YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    fail("key '" + o.key + "' has a malformed value '" + o.value + "': " + e.msg);
  }
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node cur = root;
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& part = parts[i];
    const bool last = i + 1 == parts.size();
    if (cur.IsSequence()) {
      char* end = nullptr;
      const long index = std::strtol(part.c_str(), &end, 10);
      if (end != part.c_str() + part.size() || index < 0 ||
          static_cast<std::size_t>(index) >= cur.size())
        fail("key '" + o.key + "': '" + walked + "' is a list of " + std::to_string(cur.size()) +
             " items; '" + part + "' is not an index into it");
      if (last) {
        cur[static_cast<std::size_t>(index)] = value;
        return;
      }
      YAML::Node next = cur[static_cast<std::size_t>(index)];
      cur.reset(next);
    } else {
      if (!cur.IsMap() && !cur.IsNull())
        fail("key '" + o.key + "': '" + walked + "' holds a value, not a section");
      if (last) {
        cur[part] = value;
        return;
      }
      YAML::Node next = cur[part];
      if (!next.IsDefined() || next.IsNull()) {
        // A missing list is a list of no items; a missing section is created.
        const std::string& following = parts[i + 1];
        const bool index_next = std::all_of(following.begin(), following.end(),
                                            [](char c) { return c >= '0' && c <= '9'; });
        if (index_next)
          fail("key '" + o.key + "': '" + walked + (walked.empty() ? "" : ".") + part +
               "' is a list of 0 items; '" + following + "' is not an index into it");
        cur[part] = YAML::Node(YAML::NodeType::Map);
        next = cur[part];
      }
      cur.reset(next);
    }
    walked += (walked.empty() ? "" : ".") + part;
  }
}

// Where the second YAML document of `text` starts (its first node; the document marker when
// it holds none), or nothing for a text of one document. Counted with the parser and at most
// two documents, not YAML::LoadAll: on some junk (a lone ',') yaml-cpp 0.7 reports an endless
// run of empty documents at the same place without advancing, and LoadAll never returns; a
// "document" that starts where the first one did is that, not a second document.
class DocumentCounter : public YAML::EventHandler {
 public:
  int documents = 0;
  std::optional<YAML::Mark> first_start, second_start, second_node;

  void OnDocumentStart(const YAML::Mark& mark) override {
    ++documents;
    (documents == 1 ? first_start : second_start) = mark;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override { Node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string&) override {
    Node(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    Node(mark);
  }
  void OnMapEnd() override {}

 private:
  void Node(const YAML::Mark& mark) {
    if (documents == 2 && !second_node) second_node = mark;
  }
};

std::optional<YAML::Mark> SecondDocument(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentCounter counter;
  while (counter.documents < 2 && parser.HandleNextDocument(counter)) {
  }
  if (counter.documents < 2 || !counter.first_start || !counter.second_start ||
      counter.second_start->pos <= counter.first_start->pos)
    return std::nullopt;
  if (counter.second_node && counter.second_node->line >= 0) return counter.second_node;
  return counter.second_start;
}

Scenario Load(const std::string& text, const fs::path& file,
              const std::vector<ScenarioOverride>& overrides) {
  Scenario scenario;
  scenario.source.file = file;
  if (!file.empty()) {
    std::error_code ec;
    scenario.source.directory = fs::absolute(file, ec).parent_path().lexically_normal();
  }
  LoadContext ctx;
  ctx.source = &scenario.source;
  ctx.file_label = file.empty() ? std::string("scenario") : file.string();

  // Parse; a syntax error names the file, line and column of the fault.
  YAML::Node root;
  try {
    // One document per file: a second one (after `---`) would be dropped unseen.
    if (const std::optional<YAML::Mark> second = SecondDocument(text)) {
      throw InputError(ctx.file_label +
                       (second->line >= 0 ? ":" + std::to_string(second->line + 1)
                                          : std::string()) +
                       ": a scenario file holds one YAML document; a second one starts here "
                       "(after a '---' line): merge them or remove it");
    }
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(ctx.file_label + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(ctx.file_label + ": malformed YAML: " + e.msg);
  }
  if (!root.IsMap() && !(root.IsNull() && !overrides.empty()))
    throw InputError(ctx.file_label + ":1:1: a scenario must be a map of keys, got " +
                     Describe(root));

  // Overrides edit the document, then everything is read and checked in one pass.
  for (const auto& o : overrides) {
    ApplyOverride(root, o);
    ctx.overrides.push_back(&o);
  }
  Reader reader(ctx, YAML::Node(), "");
  reader.ReadStruct("", root, scenario);
  // Seeded layouts and the derived start pose (app/scenario_layout.hpp); their errors name
  // the key where it was written.
  try {
    ResolveLayouts(scenario);
  } catch (const core::ConfigError& e) {
    const std::string prefix = "key '" + e.key() + "' ";
    std::string message = e.what();
    if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
    ctx.Fail(e.key(), message);
  }

  // A real camera's line is 8-20 px wide, flat-topped where it saturates and Gaussian-like
  // where it does not, and a consumer line laser's 2 mm sheet lights a band of the ground: on
  // the hw backend the stripe centre defaults to `apex` (docs/roughness.md, "Stripe centres on
  // real cameras", "Why gravel reads low on the webcam") unless the scenario or --set chooses
  // one.
  const bool extraction_given =
      root.IsMap() && root["processing"].IsMap() && root["processing"]["extraction"].IsDefined();
  if (scenario.backend == "hw" && !extraction_given)
    scenario.processing.extraction = core::Extraction::kApex;
  // Nor does the window alignment help on such a line: on simulated webcam images it took
  // the line's halo for texture (gravel -26.7 %, the search 9.6 px off), and with the guard
  // following the line it is still worse than none (-12.5 % against -10.6 %; docs/hardware.md,
  // "Processing defaults"): on the hw backend it is off unless the scenario or --set sets it.
  const bool alignment_given = root.IsMap() && root["processing"].IsMap() &&
                               root["processing"]["window_alignment_px"].IsDefined();
  if (scenario.backend == "hw" && !alignment_given) scenario.processing.window_alignment_px = 0;

  // replay:DIR is relative to the scenario file (or the working directory when given on
  // the command line).
  if (scenario.backend.rfind("replay:", 0) == 0) {
    fs::path dir(scenario.backend.substr(7));
    if (dir.is_relative()) {
      const fs::path base = ctx.OverrideOf("backend") || scenario.source.directory.empty()
                                ? fs::current_path()
                                : scenario.source.directory;
      dir = (base / dir).lexically_normal();
    }
    scenario.backend = "replay:" + dir.string();
  }
  return scenario;
}

}  // namespace

ScenarioOverride ParseSetArgument(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + text + ": expected KEY=VALUE with a dotted key, e.g. " +
                     "lighting.sun.irradiance_w_m2=800");
  // Blanks around the key and the value are not part of them ("focal_px = 400").
  const auto trim = [](std::string t) {
    const auto b = t.find_first_not_of(" \t");
    if (b == std::string::npos) return std::string();
    return t.substr(b, t.find_last_not_of(" \t") - b + 1);
  };
  const std::string key = trim(text.substr(0, eq));
  if (key.empty())
    throw InputError("--set " + text + ": expected KEY=VALUE with a dotted key, e.g. " +
                     "lighting.sun.irradiance_w_m2=800");
  return {key, trim(text.substr(eq + 1)), "--set " + text};
}

std::vector<ScenarioOverride> CommandLineOverrides(const std::vector<std::string>& sets,
                                                   const std::string& seed,
                                                   const std::string& frames,
                                                   const std::string& backend) {
  std::vector<ScenarioOverride> overrides;
  for (const auto& s : sets) overrides.push_back(ParseSetArgument(s));
  // The dedicated flags after every --set, so `--seed 5` wins over `--set seed=4`.
  const std::pair<const char*, const std::string*> flags[] = {
      {"seed", &seed}, {"frames", &frames}, {"backend", &backend}};
  for (const auto& [key, value] : flags)
    if (!value->empty()) overrides.push_back({key, *value, "--" + std::string(key) + " " + *value});
  // --backend is a string as written: "replay:" is not a YAML map of one key.
  if (!backend.empty()) overrides.back().literal = true;
  return overrides;
}

Scenario LoadScenario(const fs::path& file, const std::vector<ScenarioOverride>& overrides) {
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw InputError(file.string() + ": is a folder, not a scenario file");
  std::ifstream in(file, std::ios::binary);
  // A relative path names what was tried: the absolute path and the working directory.
  if (!in)
    throw MissingFileError(file.string() + ": cannot open the scenario file" +
                           (file.is_relative()
                                ? " (looked for " + fs::absolute(file, ec).string() +
                                      "; working directory " + fs::current_path(ec).string() + ")"
                                : std::string()));
  std::ostringstream text;
  text << in.rdbuf();
  // A file with nothing but blanks and comments is a mistake (a truncated copy, the wrong
  // file), even when --set or --frames would fill the scenario from the defaults.
  bool empty = false;
  try {
    empty = YAML::Load(text.str()).IsNull();
  } catch (const YAML::Exception&) {
    // Not empty; Load below names the line of the fault.
  }
  if (empty)
    throw InputError(file.string() +
                     ": the scenario file is empty (a scenario is a map of keys, e.g. "
                     "'name: demo'; scenarios/quickstart.yaml is a start)");
  return Load(text.str(), file, overrides);
}

Scenario LoadScenarioFromText(const std::string& text, const fs::path& file,
                              const std::vector<ScenarioOverride>& overrides) {
  return Load(text, file, overrides);
}

void CheckOverride(const ScenarioOverride& override_value) {
  Load("{}", fs::path(), {override_value});
}

}  // namespace roughscan::app
