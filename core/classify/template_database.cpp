#include "core/classify/template_database.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <system_error>

#include <opencv2/core.hpp>

#include "core/base/math.hpp"
#include "core/base/median.hpp"
#include "core/classify/colour_cue.hpp"

namespace roughscan::core {

namespace {

using core::kNaN;  // core/base/math.hpp
constexpr const char* kFormat = "roughscan-surface-templates";
constexpr int kMaxVersion = 2;

std::string Join(const std::vector<double>& v) {
  std::ostringstream os;
  os.precision(6);
  for (std::size_t i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v[i];
  return os.str();
}

// Reads a required key; throws naming the file and key.
cv::FileNode Require(const cv::FileNode& parent, const std::string& key, const std::string& where) {
  cv::FileNode n = parent[key];
  if (n.empty()) throw TemplateDatabaseError(where + ": missing key '" + key + "'");
  return n;
}

std::vector<double> ReadNumbers(const cv::FileNode& parent, const std::string& key,
                                const std::string& where) {
  cv::FileNode n = parent[key];
  std::vector<double> out;
  if (n.empty()) return out;
  if (!n.isSeq()) throw TemplateDatabaseError(where + ": key '" + key + "' must be a list");
  for (const auto& item : n) {
    if (!item.isReal() && !item.isInt())
      throw TemplateDatabaseError(where + ": key '" + key + "' must hold numbers");
    out.push_back(static_cast<double>(item));
  }
  return out;
}

// Every key of the map `node` must be one of `allowed`; throws naming the first other.
void CheckKeys(const cv::FileNode& node, std::initializer_list<std::string_view> allowed,
               const std::string& where) {
  if (!node.isMap()) return;
  for (const std::string& key : node.keys())
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      throw TemplateDatabaseError(where + ": unknown key '" + key + "'");
}

std::vector<std::string> ReadStrings(const cv::FileNode& parent, const std::string& key,
                                     const std::string& where) {
  std::vector<std::string> out;
  const cv::FileNode n = parent[key];
  if (n.empty()) return out;
  if (!n.isSeq()) throw TemplateDatabaseError(where + ": key '" + key + "' must be a list");
  for (const auto& item : n) {
    if (!item.isString())
      throw TemplateDatabaseError(where + ": key '" + key + "' must hold strings");
    out.push_back(static_cast<std::string>(item));
  }
  return out;
}

// The conditions record of a version-2 file (required there).
std::vector<TemplateCondition> ReadConditions(const cv::FileNode& root, int version,
                                              const std::string& origin) {
  std::vector<TemplateCondition> out;
  const cv::FileNode list = root["conditions"];
  if (list.empty()) {
    if (version >= 2)
      throw TemplateDatabaseError(origin +
                                  ": missing key 'conditions' (the conditions the "
                                  "templates were built in; version 2 requires it)");
    return out;
  }
  if (!list.isSeq()) throw TemplateDatabaseError(origin + ": key 'conditions' must be a list");
  int index = 0;
  for (const auto& n : list) {
    const std::string where = origin + ": conditions[" + std::to_string(index++) + "]";
    CheckKeys(n, {"name", "set", "runs"}, where);
    TemplateCondition c;
    c.name = static_cast<std::string>(Require(n, "name", where));
    if (c.name.empty()) throw TemplateDatabaseError(where + ": key 'name' is empty");
    c.set = ReadStrings(n, "set", where);
    c.runs = static_cast<int>(n["runs"]);
    out.push_back(std::move(c));
  }
  if (version >= 2 && out.empty())
    throw TemplateDatabaseError(origin + ": key 'conditions' is empty");
  return out;
}

// The reliability curve: both lists as long as each other, q increasing and >= 0, the
// fraction right in [0, 1] and not increasing.
void CheckReliability(const std::vector<double>& mean_z2, const std::vector<double>& right,
                      const std::string& where) {
  if (mean_z2.size() != right.size())
    throw TemplateDatabaseError(where + ": 'reliability_mean_z2' has " +
                                std::to_string(mean_z2.size()) + " values, 'reliability_right' " +
                                std::to_string(right.size()));
  for (std::size_t i = 0; i < mean_z2.size(); ++i) {
    if (!(mean_z2[i] >= 0) || !std::isfinite(mean_z2[i]) ||
        (i > 0 && !(mean_z2[i] > mean_z2[i - 1])))
      throw TemplateDatabaseError(
          where + ": 'reliability_mean_z2' must be finite, >= 0 and increasing (entry " +
          std::to_string(i) + ")");
    if (!(right[i] >= 0 && right[i] <= 1) || (i > 0 && right[i] > right[i - 1]))
      throw TemplateDatabaseError(
          where + ": 'reliability_right' must be in [0, 1] and not increasing (entry " +
          std::to_string(i) + ")");
  }
}

// The per-setting confidence calibration (`confidence_temperatures`: temperature, unknown
// threshold, logistic model, reliability curve), each entry checked.
std::vector<ConfidenceTemperature> ReadConfidenceSettings(const cv::FileNode& root,
                                                          const std::string& origin) {
  std::vector<ConfidenceTemperature> out;
  int t_index = 0;
  for (const auto& n : root["confidence_temperatures"]) {
    const std::string where =
        origin + ": confidence_temperatures[" + std::to_string(t_index++) + "]";
    CheckKeys(n,
              {"distance", "colour", "colour_weight", "min_log_spread", "temperature", "signatures",
               "held_out_accuracy", "held_out", "unknown_mean_z2", "confidence_logistic",
               "reliability_mean_z2", "reliability_right"},
              where);
    ConfidenceTemperature t;
    const std::string distance = static_cast<std::string>(Require(n, "distance", where));
    const auto parsed_distance = ParseChoice<SignatureDistance>(distance);
    if (!parsed_distance)
      throw TemplateDatabaseError(where + ": 'distance' " +
                                  ChoiceError<SignatureDistance>(distance));
    t.distance = *parsed_distance;
    t.colour = static_cast<int>(Require(n, "colour", where)) != 0;
    t.colour_weight = static_cast<double>(Require(n, "colour_weight", where));
    t.min_log_spread = static_cast<double>(Require(n, "min_log_spread", where));
    t.temperature = static_cast<double>(Require(n, "temperature", where));
    t.signatures = static_cast<int>(n["signatures"]);
    t.held_out_accuracy = static_cast<double>(n["held_out_accuracy"]);
    if (!n["held_out"].empty()) t.held_out = static_cast<std::string>(n["held_out"]);
    t.unknown_mean_z2 = static_cast<double>(n["unknown_mean_z2"]);
    if (t.held_out != "seed" && t.held_out != "condition")
      throw TemplateDatabaseError(where + ": 'held_out' must be 'seed' or 'condition', got '" +
                                  t.held_out + "'");
    for (const auto& x : n["confidence_logistic"]) t.confidence_logistic.push_back(double(x));
    if (!n["confidence_logistic"].empty() &&
        (t.confidence_logistic.size() != 3 ||
         !std::all_of(t.confidence_logistic.begin(), t.confidence_logistic.end(),
                      [](double x) { return std::isfinite(x); })))
      throw TemplateDatabaseError(where + ": 'confidence_logistic' must be 3 finite numbers, got " +
                                  std::to_string(t.confidence_logistic.size()));
    for (const auto& x : n["reliability_mean_z2"]) t.reliability_mean_z2.push_back(double(x));
    for (const auto& x : n["reliability_right"]) t.reliability_right.push_back(double(x));
    CheckReliability(t.reliability_mean_z2, t.reliability_right, where);
    if (!(t.unknown_mean_z2 >= 0))
      throw TemplateDatabaseError(where + ": 'unknown_mean_z2' must be >= 0");
    if (!(t.temperature > 0) || !std::isfinite(t.temperature))
      throw TemplateDatabaseError(where + ": 'temperature' must be > 0, got " +
                                  std::to_string(t.temperature));
    out.push_back(t);
  }
  return out;
}

// The template seeds (written as strings: FileStorage integers are 32-bit).
std::vector<std::uint64_t> ReadSeeds(const cv::FileNode& root, const std::string& origin) {
  std::vector<std::uint64_t> out;
  for (const auto& n : root["seeds"]) {
    const std::string text = static_cast<std::string>(n);
    try {
      std::size_t used = 0;
      out.push_back(std::stoull(text, &used));
      if (used != text.size()) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      throw TemplateDatabaseError(origin + ": 'seeds' must hold decimal seeds, got '" + text + "'");
    }
  }
  return out;
}

// The templates list, one class each.
std::vector<SurfaceTemplate> ReadTemplates(const cv::FileNode& root, const std::string& origin) {
  std::vector<SurfaceTemplate> out;
  const cv::FileNode list = Require(root, "templates", origin);
  if (!list.isSeq()) throw TemplateDatabaseError(origin + ": 'templates' must be a list");
  int index = 0;
  for (const auto& node : list) {
    const std::string where = origin + ": templates[" + std::to_string(index++) + "]";
    CheckKeys(node,
              {"class", "runs", "signatures", "ln_variance_mean", "ln_variance_std",
               "ln_variance_common_std", "colour_mean", "colour_std"},
              where);
    SurfaceTemplate t;
    const std::string name = static_cast<std::string>(Require(node, "class", where));
    const auto parsed = ParseSurfaceClass(name);
    if (!parsed || *parsed == SurfaceClass::kUnknown)
      throw TemplateDatabaseError(where + ": 'class' names no surface class: '" + name + "'");
    t.surface = *parsed;
    t.runs = static_cast<int>(node["runs"]);
    t.signatures = static_cast<int>(Require(node, "signatures", where));
    t.ln_variance_mean = ReadNumbers(node, "ln_variance_mean", where);
    t.ln_variance_std = ReadNumbers(node, "ln_variance_std", where);
    if (!node["ln_variance_common_std"].empty())
      t.ln_variance_common_std = static_cast<double>(node["ln_variance_common_std"]);
    t.colour_mean = ReadNumbers(node, "colour_mean", where);
    t.colour_std = ReadNumbers(node, "colour_std", where);
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace

void SignatureVariances(RoughnessSignature kind, double roughness_floor_m2,
                        std::span<const double> variance_m2,
                        std::span<const double> floor_variance_m2, std::span<double> out) {
  if (variance_m2.size() != out.size() || floor_variance_m2.size() != out.size())
    throw std::invalid_argument("SignatureVariances: " + std::to_string(variance_m2.size()) +
                                " variances, " + std::to_string(floor_variance_m2.size()) +
                                " floors, " + std::to_string(out.size()) + " outputs");
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double v = variance_m2[k];
    if (kind == RoughnessSignature::kRaw || std::isnan(v)) {
      out[k] = v;
      continue;
    }
    // corrected-median: the caller passed the median of v_f - F_f, the floor is in it.
    const bool subtract =
        kind == RoughnessSignature::kCorrected && std::isfinite(floor_variance_m2[k]);
    const double f = subtract ? floor_variance_m2[k] : 0.0;
    out[k] = std::max(v - f, roughness_floor_m2);
  }
}

void SignatureWindow::Add(std::span<const double> variance_m2, std::span<const double> floor_m2) {
  std::vector<double> v(scales_, kNaN), f(scales_, kNaN);
  for (std::size_t k = 0; k < scales_ && k < variance_m2.size(); ++k) v[k] = variance_m2[k];
  for (std::size_t k = 0; k < scales_ && k < floor_m2.size(); ++k) f[k] = floor_m2[k];
  variance_.push_back(std::move(v));
  floor_.push_back(std::move(f));
  while (static_cast<int>(variance_.size()) > frames_) {
    variance_.pop_front();
    floor_.pop_front();
  }
}

void SignatureWindow::MeanFloor(std::vector<double>& out) const {
  out.assign(scales_, kNaN);
  for (std::size_t k = 0; k < scales_; ++k) {
    double sum = 0;
    int n = 0;
    for (const auto& f : floor_)
      if (std::isfinite(f[k])) sum += f[k], ++n;
    if (n > 0) out[k] = sum / n;
  }
}

void SignatureWindow::MedianCorrected(std::vector<double>& out) const {
  out.assign(scales_, kNaN);
  for (std::size_t k = 0; k < scales_; ++k) {
    scratch_.clear();
    for (std::size_t i = 0; i < variance_.size(); ++i) {
      const double v = variance_[i][k], f = floor_[i][k];
      if (std::isfinite(v)) scratch_.push_back(v - (std::isfinite(f) ? f : 0.0));
    }
    // Too few frames measured the scale: their median is no sample of the surface.
    const double held = static_cast<double>(variance_.size());
    if (scratch_.empty() || static_cast<double>(scratch_.size()) < kMinMeasuredFrameFraction * held)
      continue;
    out[k] = MedianInPlace(scratch_.data(), scratch_.size());
  }
}

void TemplateDatabase::SelectColour(std::span<const double> all, std::vector<double>& out) const {
  out.assign(colour_features.size(), kNaN);
  for (std::size_t j = 0; j < colour_features.size(); ++j) {
    const auto i = ColourFeatureIndex(colour_features[j]);
    if (i && *i < all.size()) out[j] = all[*i];
  }
}

double LogVariance(double variance_m2) {
  if (std::isnan(variance_m2)) return kNaN;
  return std::log(std::max(variance_m2, kSignatureVarianceFloor_m2));
}

const SurfaceTemplate* TemplateDatabase::Find(SurfaceClass surface) const {
  for (const auto& t : templates)
    if (t.surface == surface) return &t;
  return nullptr;
}

void TemplateDatabase::Validate(const std::string& origin) const {
  if (scales_m.empty()) throw TemplateDatabaseError(origin + ": 'scales_m' is empty");
  for (std::size_t i = 0; i < scales_m.size(); ++i)
    if (!(scales_m[i] > 0) || (i > 0 && !(scales_m[i] > scales_m[i - 1])))
      throw TemplateDatabaseError(origin + ": 'scales_m' must be positive and increasing, got [" +
                                  Join(scales_m) + "]");
  if (running_average_frames < 1)
    throw TemplateDatabaseError(origin + ": 'running_average_frames' must be >= 1, got " +
                                std::to_string(running_average_frames));
  if (templates.empty()) throw TemplateDatabaseError(origin + ": 'templates' is empty");
  for (const auto& name : colour_features)
    if (!ColourFeatureIndex(name))
      throw TemplateDatabaseError(origin + ": 'colour_features' names no colour feature: '" + name +
                                  "'");
  if (version >= 2 && conditions.empty())
    throw TemplateDatabaseError(origin +
                                ": 'conditions' is empty (version 2 records the "
                                "conditions the templates were built in)");
  if (!(roughness_floor_m2 > 0))
    throw TemplateDatabaseError(origin + ": 'roughness_floor_m2' must be > 0");
  std::set<SurfaceClass> seen;
  for (std::size_t i = 0; i < templates.size(); ++i) {
    const SurfaceTemplate& t = templates[i];
    const std::string where = origin + ": templates[" + std::to_string(i) + "] (" +
                              std::string(SurfaceClassName(t.surface)) + ")";
    if (t.surface == SurfaceClass::kUnknown) throw TemplateDatabaseError(where + ": unknown class");
    if (!seen.insert(t.surface).second) throw TemplateDatabaseError(where + ": class listed twice");
    if (t.ln_variance_mean.size() != scales_m.size() || t.ln_variance_std.size() != scales_m.size())
      throw TemplateDatabaseError(where + ": ln_variance_mean/std must have " +
                                  std::to_string(scales_m.size()) + " values (one per scale)");
    if (t.colour_mean.size() != colour_features.size() ||
        t.colour_std.size() != colour_features.size())
      throw TemplateDatabaseError(where + ": colour_mean/std must have " +
                                  std::to_string(colour_features.size()) +
                                  " values (one per colour feature)");
    for (double s : t.ln_variance_std)
      if (s < 0) throw TemplateDatabaseError(where + ": ln_variance_std must be >= 0");
    for (double s : t.colour_std)
      if (s < 0) throw TemplateDatabaseError(where + ": colour_std must be >= 0");
    if (!(t.ln_variance_common_std >= 0) || !std::isfinite(t.ln_variance_common_std))
      throw TemplateDatabaseError(where + ": ln_variance_common_std must be a number >= 0");
    bool any = false;
    for (double m : t.ln_variance_mean) any = any || std::isfinite(m);
    if (!any) throw TemplateDatabaseError(where + ": no scale has a mean");
  }
}

TemplateDatabase LoadTemplateDatabase(const std::filesystem::path& file) {
  const std::string origin = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw TemplateDatabaseError(origin + ": template database not found");
  cv::FileStorage fs;
  try {
    fs.open(origin, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
  } catch (const cv::Exception& e) {
    throw TemplateDatabaseError(origin + ": not a readable YAML template database (" + e.msg + ")");
  }
  if (!fs.isOpened()) throw TemplateDatabaseError(origin + ": cannot open");
  const cv::FileNode root = fs.root();

  TemplateDatabase db;
  const std::string format = static_cast<std::string>(Require(root, "format", origin));
  if (format != kFormat)
    throw TemplateDatabaseError(origin + ": 'format' must be '" + kFormat + "', got '" + format +
                                "'");
  db.version = static_cast<int>(Require(root, "version", origin));
  if (db.version < 1 || db.version > kMaxVersion)
    throw TemplateDatabaseError(origin + ": version " + std::to_string(db.version) +
                                " is not supported (this build reads versions 1 to " +
                                std::to_string(kMaxVersion) + ")");
  CheckKeys(root,
            {"format",
             "version",
             "scales_m",
             "running_average_frames",
             "detrend",
             "extraction",
             "stripe_signal",
             "reject_weak_rows",
             "weak_row_confidence",
             "despike",
             "despike_half_width_rows",
             "despike_threshold",
             "despike_floor_m",
             "roughness_signature",
             "roughness_floor_m2",
             "conditions",
             "confidence_temperatures",
             "colour_features",
             "built_with",
             "seeds",
             "templates"},
            origin);
  if (db.version >= 2) {
    const std::string kind = static_cast<std::string>(Require(root, "roughness_signature", origin));
    const auto parsed = ParseChoice<RoughnessSignature>(kind);
    if (!parsed)
      throw TemplateDatabaseError(origin + ": 'roughness_signature' " +
                                  ChoiceError<RoughnessSignature>(kind));
    db.roughness_signature = *parsed;
    db.roughness_floor_m2 = static_cast<double>(Require(root, "roughness_floor_m2", origin));
  }
  db.conditions = ReadConditions(root, db.version, origin);
  db.scales_m = ReadNumbers(root, "scales_m", origin);
  db.running_average_frames = static_cast<int>(Require(root, "running_average_frames", origin));
  db.detrend = static_cast<std::string>(Require(root, "detrend", origin));
  db.extraction = static_cast<std::string>(Require(root, "extraction", origin));
  if (!root["stripe_signal"].empty())
    db.stripe_signal = static_cast<std::string>(root["stripe_signal"]);
  if (!root["reject_weak_rows"].empty())
    db.reject_weak_rows = static_cast<int>(root["reject_weak_rows"]) != 0;
  if (!root["weak_row_confidence"].empty())
    db.weak_row_confidence = static_cast<double>(root["weak_row_confidence"]);
  if (!root["despike"].empty()) db.despike = static_cast<std::string>(root["despike"]);
  if (db.despike != "none") {
    db.despike_half_width_rows = static_cast<int>(Require(root, "despike_half_width_rows", origin));
    db.despike_threshold = static_cast<double>(Require(root, "despike_threshold", origin));
    db.despike_floor_m = static_cast<double>(Require(root, "despike_floor_m", origin));
  }
  db.confidence_temperatures = ReadConfidenceSettings(root, origin);
  for (const auto& n : root["colour_features"])
    db.colour_features.push_back(static_cast<std::string>(n));
  db.built_with = static_cast<std::string>(root["built_with"]);
  db.seeds = ReadSeeds(root, origin);
  db.templates = ReadTemplates(root, origin);
  db.Validate(origin);
  return db;
}

void SaveTemplateDatabase(const TemplateDatabase& db, const std::filesystem::path& file) {
  db.Validate(file.string());
  std::error_code ec;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
  // The extension tells FileStorage the format, so the temporary keeps ".yaml".
  const std::filesystem::path tmp = file.string() + ".tmp.yaml";
  {
    cv::FileStorage fs(tmp.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    if (!fs.isOpened()) throw TemplateDatabaseError(file.string() + ": cannot write");
    fs.writeComment(
        "roughscan surface templates: per class, mean and spread of ln(variance / 1 m^2) of "
        "the running-averaged multiscale signature (docs/templates.md)");
    fs << "format" << kFormat;
    fs << "version" << db.version;
    fs << "scales_m" << db.scales_m;
    fs << "running_average_frames" << db.running_average_frames;
    fs << "detrend" << db.detrend;
    fs << "extraction" << db.extraction;
    fs << "stripe_signal" << db.stripe_signal;
    fs << "reject_weak_rows" << static_cast<int>(db.reject_weak_rows);
    fs << "weak_row_confidence" << db.weak_row_confidence;
    fs << "despike" << db.despike;
    if (db.despike != "none") {
      fs << "despike_half_width_rows" << db.despike_half_width_rows;
      fs << "despike_threshold" << db.despike_threshold;
      fs << "despike_floor_m" << db.despike_floor_m;
    }
    if (db.version >= 2) {
      fs << "roughness_signature" << std::string(ChoiceName(db.roughness_signature));
      fs << "roughness_floor_m2" << db.roughness_floor_m2;
    }
    if (!db.conditions.empty()) {
      fs << "conditions"
         << "[";
      for (const auto& c : db.conditions) {
        fs << "{";
        fs << "name" << c.name;
        fs << "set"
           << "[";
        for (const auto& kv : c.set) fs << kv;
        fs << "]";
        fs << "runs" << static_cast<int>(c.runs);
        fs << "}";
      }
      fs << "]";
    }
    if (!db.confidence_temperatures.empty()) {
      fs << "confidence_temperatures"
         << "[";
      for (const auto& t : db.confidence_temperatures) {
        fs << "{";
        fs << "distance" << std::string(ChoiceName(t.distance));
        fs << "colour" << static_cast<int>(t.colour);
        fs << "colour_weight" << t.colour_weight;
        fs << "min_log_spread" << t.min_log_spread;
        fs << "temperature" << t.temperature;
        fs << "signatures" << static_cast<int>(t.signatures);
        fs << "held_out_accuracy" << t.held_out_accuracy;
        if (db.version >= 2) {
          fs << "held_out" << t.held_out;
          fs << "unknown_mean_z2" << t.unknown_mean_z2;
          if (!t.confidence_logistic.empty()) {
            fs << "confidence_logistic"
               << "[:";
            for (double x : t.confidence_logistic) fs << x;
            fs << "]";
          }
          if (!t.reliability_mean_z2.empty()) {
            fs << "reliability_mean_z2"
               << "[:";
            for (double x : t.reliability_mean_z2) fs << x;
            fs << "]";
            fs << "reliability_right"
               << "[:";
            for (double x : t.reliability_right) fs << x;
            fs << "]";
          }
        }
        fs << "}";
      }
      fs << "]";
    }
    fs << "colour_features"
       << "[";
    for (const auto& f : db.colour_features) fs << f;
    fs << "]";
    fs << "built_with" << db.built_with;
    fs << "seeds"
       << "[";
    for (auto s : db.seeds) fs << std::to_string(s);
    fs << "]";
    fs << "templates"
       << "[";
    for (const auto& t : db.templates) {
      std::vector<double> std_mm;
      for (double m : t.ln_variance_mean) std_mm.push_back(std::exp(0.5 * m) * 1e3);
      fs.writeComment(std::string(SurfaceClassName(t.surface)) + ": std (mm) per scale " +
                      Join(std_mm));
      fs << "{";
      fs << "class" << std::string(SurfaceClassName(t.surface));
      fs << "runs" << static_cast<int>(t.runs);
      fs << "signatures" << static_cast<int>(t.signatures);
      fs << "ln_variance_mean" << t.ln_variance_mean;
      fs << "ln_variance_std" << t.ln_variance_std;
      if (t.ln_variance_common_std > 0) fs << "ln_variance_common_std" << t.ln_variance_common_std;
      fs << "colour_mean" << t.colour_mean;
      fs << "colour_std" << t.colour_std;
      fs << "}";
    }
    fs << "]";
    fs.release();
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) throw TemplateDatabaseError(file.string() + ": cannot replace: " + ec.message());
}

TemplateAccumulator::TemplateAccumulator(std::vector<double> scales_m, std::size_t colour_features)
    : scales_m_(std::move(scales_m)), colour_features_(colour_features) {}

TemplateAccumulator::ClassData& TemplateAccumulator::Data(SurfaceClass surface) {
  auto [it, inserted] = data_.try_emplace(surface);
  if (inserted) {
    const auto init = [](Moments& m, std::size_t n) {
      m.sum.assign(n, 0.0);
      m.sum_sq.assign(n, 0.0);
      m.count.assign(n, 0);
    };
    init(it->second.shape, scales_m_.size());
    init(it->second.colour, colour_features_);
  }
  return it->second;
}

void TemplateAccumulator::Add(SurfaceClass surface, std::span<const double> variance_m2,
                              std::span<const double> colour, std::int64_t run) {
  if (variance_m2.size() != scales_m_.size())
    throw std::invalid_argument("TemplateAccumulator::Add: " + std::to_string(variance_m2.size()) +
                                " variances for " + std::to_string(scales_m_.size()) + " scales");
  if (colour.size() != colour_features_)
    throw std::invalid_argument("TemplateAccumulator::Add: " + std::to_string(colour.size()) +
                                " colour features, expected " + std::to_string(colour_features_));
  ClassData& d = Data(surface);
  const auto add = [](Moments& m, std::size_t k, double y) {
    if (!std::isfinite(y)) return;
    m.sum[k] += y;
    m.sum_sq[k] += y * y;
    ++m.count[k];
  };
  for (std::size_t k = 0; k < scales_m_.size(); ++k) add(d.shape, k, LogVariance(variance_m2[k]));
  for (std::size_t k = 0; k < colour_features_; ++k) add(d.colour, k, colour[k]);
  ++d.signatures;
  if (run >= 0) {
    std::vector<double> y(scales_m_.size());
    for (std::size_t k = 0; k < y.size(); ++k) y[k] = LogVariance(variance_m2[k]);
    d.y.push_back(std::move(y));
    d.run.push_back(run);
  }
}

namespace {
// The common-offset model of one class (TemplateAccumulator::Finish): per run the mean of
// y - mu over its signatures and finite scales; the std of those offsets over the runs;
// the per-scale std of y - mu - o_run. False (nothing changed) with fewer than two runs or
// when some signature's run is unknown.
bool CommonOffsetModel(const std::vector<std::vector<double>>& y,
                       const std::vector<std::int64_t>& run, std::int64_t signatures,
                       const std::vector<double>& mu, std::vector<double>& sd, double& common_sd) {
  if (static_cast<std::int64_t>(y.size()) != signatures) return false;
  std::map<std::int64_t, std::pair<double, int>> offsets;  // run -> (sum, count)
  for (std::size_t i = 0; i < y.size(); ++i)
    for (std::size_t k = 0; k < mu.size(); ++k)
      if (std::isfinite(y[i][k]) && std::isfinite(mu[k])) {
        auto& o = offsets[run[i]];
        o.first += y[i][k] - mu[k];
        ++o.second;
      }
  if (offsets.size() < 2) return false;
  double s1 = 0, s2 = 0;
  for (const auto& [r, o] : offsets) {
    const double off = o.first / o.second;
    s1 += off;
    s2 += off * off;
  }
  const double n = static_cast<double>(offsets.size());
  common_sd = std::sqrt(std::max(0.0, (s2 - s1 * s1 / n) / (n - 1)));
  for (std::size_t k = 0; k < mu.size(); ++k) {
    double a = 0, b = 0;
    int m = 0;
    for (std::size_t i = 0; i < y.size(); ++i) {
      if (!std::isfinite(y[i][k]) || !std::isfinite(mu[k])) continue;
      const auto& o = offsets[run[i]];
      const double e = y[i][k] - mu[k] - o.first / o.second;
      a += e;
      b += e * e;
      ++m;
    }
    if (m >= 2) sd[k] = std::sqrt(std::max(0.0, (b - a * a / m) / (m - 1)));
  }
  return true;
}
}  // namespace

void TemplateAccumulator::CountRun(SurfaceClass surface) { ++Data(surface).runs; }

std::int64_t TemplateAccumulator::signatures(SurfaceClass surface) const {
  const auto it = data_.find(surface);
  return it == data_.end() ? 0 : it->second.signatures;
}

std::vector<SurfaceTemplate> TemplateAccumulator::Finish() const {
  // Mean and sample standard deviation from the sums: sd^2 = (S2 - S1^2/n) / (n - 1).
  const auto finish = [](const Moments& m, std::vector<double>& mean, std::vector<double>& sd) {
    mean.assign(m.sum.size(), kNaN);
    sd.assign(m.sum.size(), kNaN);
    for (std::size_t k = 0; k < m.sum.size(); ++k) {
      const double n = static_cast<double>(m.count[k]);
      if (n < 1) continue;
      mean[k] = m.sum[k] / n;
      sd[k] =
          n < 2 ? 0.0 : std::sqrt(std::max(0.0, (m.sum_sq[k] - m.sum[k] * m.sum[k] / n) / (n - 1)));
    }
  };
  std::vector<SurfaceTemplate> out;
  for (SurfaceClass c : kMeasurableClasses) {
    const auto it = data_.find(c);
    if (it == data_.end() || it->second.signatures == 0) continue;
    SurfaceTemplate t;
    t.surface = c;
    t.runs = it->second.runs;
    t.signatures = it->second.signatures;
    finish(it->second.shape, t.ln_variance_mean, t.ln_variance_std);
    CommonOffsetModel(it->second.y, it->second.run, it->second.signatures, t.ln_variance_mean,
                      t.ln_variance_std, t.ln_variance_common_std);
    finish(it->second.colour, t.colour_mean, t.colour_std);
    out.push_back(std::move(t));
  }
  return out;
}

}  // namespace roughscan::core
