#include "app/template_build.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <set>
#include <tuple>

#include "app/backend.hpp"
#include "app/experiments.hpp"
#include "app/verbs.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/pipeline.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;

// "FILE:LINE:COL: key 'K' message" (yaml-cpp marks are 0-based).
[[noreturn]] void PlanFail(const fs::path& file, const YAML::Node& node, const std::string& key,
                           const std::string& message) {
  const YAML::Mark m = node.Mark();
  const std::string where = m.line < 0 ? file.string()
                                       : file.string() + ":" + std::to_string(m.line + 1) + ":" +
                                             std::to_string(m.column + 1);
  throw InputError(where + ": key '" + key + "' " + message);
}

void PlanKeys(const fs::path& file, const YAML::Node& map, const std::string& prefix,
              std::initializer_list<std::string_view> allowed) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      PlanFail(file, kv.first, prefix + key, "is not a plan key (" + list + ")");
    }
  }
}

std::vector<std::uint64_t> PlanSeeds(const fs::path& file, const YAML::Node& node,
                                     const std::string& key) {
  std::vector<std::uint64_t> out;
  if (!node) return out;
  if (!node.IsSequence()) PlanFail(file, node, key, "must be a list of seeds");
  for (const auto& item : node) {
    std::uint64_t v = 0;
    const std::string text = item.IsScalar() ? item.Scalar() : "";
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || ptr != text.data() + text.size())
      PlanFail(file, item, key, "must hold decimal seeds, got '" + text + "'");
    out.push_back(v);
  }
  return out;
}

PlanCondition ReadCondition(const fs::path& file, const YAML::Node& node, std::size_t index) {
  const std::string prefix = "conditions[" + std::to_string(index) + "]";
  if (!node.IsMap()) PlanFail(file, node, prefix, "must be a map with 'name'");
  PlanKeys(file, node, prefix + ".", {"name", "set", "head_height_scale", "seeds"});
  PlanCondition c;
  if (!node["name"] || !node["name"].IsScalar() || node["name"].Scalar().empty())
    PlanFail(file, node, prefix + ".name", "is required (a name for the condition)");
  c.name = node["name"].Scalar();
  if (const YAML::Node set = node["set"]) {
    if (!set.IsMap()) PlanFail(file, set, prefix + ".set", "must be a map of scenario keys");
    for (const auto& kv : set) {
      const std::string key = kv.first.as<std::string>();
      if (!kv.second.IsScalar())
        PlanFail(file, kv.second, prefix + ".set." + key, "must be a scalar");
      c.set.push_back(key + "=" + kv.second.Scalar());
    }
  }
  if (const YAML::Node h = node["head_height_scale"]) {
    double v = 0;
    const std::string text = h.IsScalar() ? h.Scalar() : "";
    auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !(v >= 0.5) ||
        !(v <= 2.0))
      PlanFail(file, h, prefix + ".head_height_scale",
               "must be a number in [0.5, 2], got '" + text + "'");
    c.head_height_scale = v;
  }
  c.seeds = PlanSeeds(file, node["seeds"], prefix + ".seeds");
  if (node["seeds"] && c.seeds.empty())
    PlanFail(file, node["seeds"], prefix + ".seeds",
             "must not be empty (leave it out for the plan's)");
  return c;
}

// The head raised by `scale` over the ground: camera and pan/tilt base move up, rigidly
// (the laser planes are in camera coordinates and move with it).
core::Calibration Raised(core::Calibration calibration, double scale) {
  calibration.robot_from_camera.translation().z() *= scale;
  calibration.robot_from_ptu_base.translation().z() *= scale;
  return calibration;
}

// The signatures of one template run, as a frame observer: every measured frame whose
// running average holds K measured frames of `surface` gives one (the averaged multiscale
// variance, the averaged noise floor and the averaged colour cue of the same frames).
class SignatureCollector : public core::FrameObserver {
 public:
  SignatureCollector(const Scenario& scenario, const Backend& backend,
                     const core::RoughnessPipeline& pipeline, Signature prototype,
                     std::vector<Signature>& out)
      : k_(scenario.processing.running_average_frames),
        simulator_(backend.simulator),
        pipeline_(pipeline),
        prototype_(std::move(prototype)),
        out_(out),
        colour_average_(k_),
        window_(k_, scenario.processing.scales_m.size()) {}

  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming&) override {
    if (!result || !result->has_measurement) return;
    core::ColourFeatures cue;
    if (MeasureFrameColour(frame.bgr, pipeline_.stripe_windows(), cue)) colour_average_.Add(cue);
    window_.Add(result->instant_variance_m2, result->noise_floor_variance_m2);
    // A signature once the running average holds K measured frames of this surface.
    if (++measured_ < k_) return;
    if (simulator_ && simulator_->truth().class_under_stripe != prototype_.surface) return;
    Signature s = prototype_;
    colour_average_.Mean(s.colour);
    window_.MeanFloor(s.floor_m2);
    window_.MedianCorrected(s.median_corrected_m2);
    s.variance_m2 = result->average_variance_m2;
    out_.push_back(std::move(s));
  }

 private:
  int k_;
  const sim::Simulator* simulator_;
  const core::RoughnessPipeline& pipeline_;
  Signature prototype_;
  std::vector<Signature>& out_;
  ColourAverage colour_average_;
  core::SignatureWindow window_;
  std::int64_t measured_ = 0;
};

// One template run of `scenario` on its (single-class) terrain, head raised by `scale`.
void RunTemplate(const Scenario& scenario, double head_height_scale, Signature prototype,
                 std::vector<Signature>& out, FrameProgress& progress) {
  const core::Calibration scenario_calibration =
      Raised(CalibrationFor(scenario), head_height_scale);
  Backend backend = MakeBackend(scenario, scenario_calibration);
  const core::Calibration calibration =
      PipelineCalibration(scenario, backend, scenario_calibration);
  if (backend.platform) backend.platform->SetVelocity(scenario.platform.speed_m_s, 0.0);
  core::RoughnessPipeline pipeline(calibration, scenario.processing);
  SignatureCollector signatures(scenario, backend, pipeline, std::move(prototype), out);
  core::FrameLoop loop(*backend.head, &pipeline, scenario.frames);
  loop.AddObserver(signatures);
  loop.AddObserver(progress);
  loop.Run();
}

// The roughness and colour features of a signature in a database's form.
void Features(const core::TemplateDatabase& db, const Signature& s, std::vector<double>& variance,
              std::vector<double>& colour) {
  variance.resize(s.variance_m2.size());
  const bool median = db.roughness_signature == core::RoughnessSignature::kCorrectedMedian;
  core::SignatureVariances(db.roughness_signature, db.roughness_floor_m2,
                           median ? s.median_corrected_m2 : s.variance_m2, s.floor_m2, variance);
  db.SelectColour(s.colour, colour);
}

}  // namespace

core::TemplateCondition PlanCondition::Record() const {
  core::TemplateCondition c;
  c.name = name;
  c.set = set;
  if (head_height_scale != 1.0) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "head_height_scale=%.6g", head_height_scale);
    c.set.emplace_back(buf);
  }
  if (!seeds.empty()) {
    std::string list;
    for (auto seed : seeds) list += (list.empty() ? "" : ",") + std::to_string(seed);
    c.set.push_back("seeds=" + list);
  }
  return c;
}

bool IsTemplatePlan(const fs::path& file) {
  try {
    const YAML::Node root = YAML::LoadFile(file.string());
    return root.IsMap() && root["conditions"];
  } catch (const YAML::Exception&) {
    return false;  // the scenario loader reports what is wrong with it
  }
}

TemplatePlan LoadTemplatePlan(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    throw InputError(file.string() + ": not a readable plan (" + e.what() + ")");
  }
  if (!root.IsMap()) throw InputError(file.string() + ": a plan must be a YAML map");
  PlanKeys(file, root, "", {"base", "frames", "seeds", "eval_seeds", "mixed", "conditions"});
  TemplatePlan plan;
  plan.file = file;
  const auto resolve = [&](const std::string& key) {
    const YAML::Node n = root[key];
    if (!n.IsScalar() || n.Scalar().empty()) PlanFail(file, n, key, "must name a YAML file");
    fs::path p = file.parent_path() / n.Scalar();
    if (!fs::is_regular_file(p)) PlanFail(file, n, key, "names no file: " + p.string());
    return p;
  };
  if (!root["base"]) PlanFail(file, root, "base", "is required (the base scenario)");
  plan.base = resolve("base");
  if (root["mixed"]) plan.mixed = resolve("mixed");
  if (const YAML::Node f = root["frames"]) {
    if (!f.IsScalar()) PlanFail(file, f, "frames", "must be a number of frames");
    plan.frames = f.Scalar();
  }
  plan.seeds = PlanSeeds(file, root["seeds"], "seeds");
  plan.eval_seeds = PlanSeeds(file, root["eval_seeds"], "eval_seeds");
  const YAML::Node list = root["conditions"];
  if (!list.IsSequence() || list.size() == 0)
    PlanFail(file, list, "conditions", "must be a non-empty list of conditions");
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    plan.conditions.push_back(ReadCondition(file, list[i], i));
    if (!names.insert(plan.conditions.back().name).second)
      PlanFail(file, list[i], "conditions[" + std::to_string(i) + "].name",
               "repeats the name '" + plan.conditions.back().name + "'");
  }
  return plan;
}

void CollectSignatures(const fs::path& base, const std::vector<ScenarioOverride>& overrides,
                       const PlanCondition& condition, std::size_t condition_index,
                       const std::vector<core::SurfaceClass>& classes,
                       const std::vector<std::uint64_t>& plan_seeds, FrameProgress& progress,
                       std::vector<Signature>& out) {
  const std::vector<std::uint64_t>& seeds = condition.SeedsOr(plan_seeds);
  std::vector<ScenarioOverride> all = overrides;
  for (const auto& kv : condition.set) {
    ScenarioOverride o = ParseSetArgument(kv);
    o.origin = "condition '" + condition.name + "' " + kv;
    all.push_back(o);
  }
  const Scenario scenario = LoadScenario(base, all);
  if (scenario.backend != "sim")
    throw InputError(scenario.source.Where("backend") +
                     ": templates are built on the simulator (backend: sim), got '" +
                     scenario.backend + "'");
  for (core::SurfaceClass surface : classes)
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      Scenario s = scenario;
      s.seed = seeds[i];
      s.terrain.base.type = sim::TerrainSurfaceOf(surface);
      s.terrain.regions.clear();
      s.classification.enabled = false;
      Signature prototype;
      prototype.surface = surface;
      prototype.seed_index = i;
      prototype.seed = seeds[i];
      prototype.condition_index = condition_index;
      RunTemplate(s, condition.head_height_scale, prototype, out, progress);
    }
}

core::TemplateDatabase DatabaseHeader(const Scenario& base, const SignatureForm& form) {
  core::TemplateDatabase db;
  db.version = 2;
  db.scales_m = base.processing.scales_m;
  db.running_average_frames = base.processing.running_average_frames;
  db.detrend = std::string(core::ChoiceName(base.processing.detrend));
  db.extraction = std::string(core::ChoiceName(base.processing.extraction));
  db.stripe_signal = std::string(core::ChoiceName(base.processing.stripe_signal));
  db.reject_weak_rows = base.processing.reject_weak_rows;
  db.weak_row_confidence = base.processing.weak_row_confidence;
  db.despike = std::string(core::ChoiceName(base.processing.despike));
  db.despike_half_width_rows = base.processing.despike_half_width_rows;
  db.despike_threshold = base.processing.despike_threshold;
  db.despike_floor_m = base.processing.despike_floor_m;
  db.roughness_signature = form.roughness;
  db.roughness_floor_m2 = form.roughness_floor_m2;
  db.colour_features = form.colour_features;
  return db;
}

core::TemplateDatabase MakeDatabase(const core::TemplateDatabase& header,
                                    const std::vector<Signature>& signatures,
                                    const SignatureFilter& keep) {
  core::TemplateAccumulator accumulator(header.scales_m, header.colour_features.size());
  std::vector<double> variance, colour;
  for (const Signature& s : signatures) {
    if (!keep(s)) continue;
    Features(header, s, variance, colour);
    // The run: one class on one seed in one condition (the common offset's unit).
    accumulator.Add(s.surface, variance, colour,
                    static_cast<std::int64_t>(s.condition_index * 65536 + s.seed_index));
  }
  core::TemplateDatabase db = header;
  db.templates = accumulator.Finish();
  return db;
}

namespace {

ClassifiedSignature ClassifiedRecord(const Signature& s, const core::Classification& c,
                                     const core::ClassifierOptions& options) {
  ClassifiedSignature r;
  r.surface = s.surface;
  r.nearest = c.nearest;
  r.unknown = c.unknown;
  r.condition_index = s.condition_index;
  r.distance = options.distance;
  r.colour = options.use_colour;
  r.margin = c.margin;
  r.mean_z2 = c.mean_z2;
  r.posterior = c.posterior;
  r.confidence = c.confidence;
  return r;
}

// Groups up to this many are held out in subsets (2^groups folds); more: one at a time.
constexpr std::size_t kMaxSubsetGroups = 12;

// Held-out classifications of one calibration fold.
struct HeldOut {
  std::vector<std::vector<double>> distances;  // to every template
  std::vector<int> truth;                      // index of the true template
  std::vector<double> mean_z2, margin;
  std::vector<bool> right;
};

// Templates from the groups not in `out_groups` classify the held-out groups' signatures;
// appends to `out` (and `records`). A fold that leaves a class without signatures is
// skipped.
void HeldOutFold(const core::TemplateDatabase& db, const std::vector<Signature>& signatures,
                 const std::function<std::size_t(const Signature&)>& group,
                 const std::vector<bool>& out_groups, const core::ClassifierOptions& options,
                 HeldOut& out, std::vector<ClassifiedSignature>* records) {
  // A signature of no group (group(s) >= groups: in `templates transfer`, the single
  // conditions' and the eval seeds' runs) is neither in the fold nor held out.
  const auto held = [&](const Signature& s) {
    const std::size_t g = group(s);
    return g < out_groups.size() && out_groups[g];
  };
  const auto in_fold = [&](const Signature& s) {
    const std::size_t g = group(s);
    return g < out_groups.size() && !out_groups[g];
  };
  core::TemplateDatabase fold = MakeDatabase(db, signatures, in_fold);
  fold.confidence_temperatures.clear();
  if (fold.templates.size() != db.templates.size()) return;
  core::SurfaceClassifier classifier(fold, options);
  std::vector<double> variance, colour;
  for (const Signature& s : signatures) {
    if (!held(s)) continue;
    int t = -1;
    for (std::size_t c = 0; c < fold.templates.size(); ++c)
      if (fold.templates[c].surface == s.surface) t = static_cast<int>(c);
    if (t < 0) continue;
    Features(fold, s, variance, colour);
    const core::Classification c = classifier.Classify(
        variance, options.use_colour ? std::span<const double>(colour) : std::span<const double>());
    const auto d = classifier.distances();
    out.distances.emplace_back(d.begin(), d.end());
    out.truth.push_back(t);
    out.mean_z2.push_back(c.mean_z2);
    out.margin.push_back(c.margin);
    out.right.push_back(c.surface == s.surface);
    if (records) records->push_back(ClassifiedRecord(s, c, options));
  }
}

}  // namespace

std::vector<core::ConfidenceTemperature> FitCalibration(
    const core::TemplateDatabase& db, const std::vector<Signature>& signatures,
    const std::function<std::size_t(const Signature&)>& group, std::size_t groups,
    const std::string& held_out, const core::ClassificationConfig& cls,
    std::vector<ClassifiedSignature>* held_out_records) {
  std::vector<core::ConfidenceTemperature> out;
  if (groups < 2) return out;  // nothing is held out with one group
  for (const auto distance : {core::SignatureDistance::kGaussian, core::SignatureDistance::kZScored,
                              core::SignatureDistance::kEuclidean})
    for (const bool use_colour : {false, true}) {
      if (use_colour && !db.has_colour()) continue;
      core::ClassifierOptions options;
      options.distance = distance;
      options.use_colour = use_colour;
      options.colour_weight = cls.colour_weight;
      options.min_log_spread = cls.min_log_spread;
      options.unknown_rule = false;
      // Leave one group out: held-out distances to every template, their true template,
      // min q and margin. The temperature also sees every subset of up to half the groups
      // held out together (HeldOutFold): with one condition out of six the held-out
      // signatures are nearly all right (the templates still hold five conditions and
      // their terrains), so a confidence fitted on them alone is too sure on a condition
      // as new as the transfer's test conditions.
      HeldOut one;
      std::vector<HeldOut> more;
      for (std::size_t g = 0; g < groups; ++g) {
        std::vector<bool> out_groups(groups, false);
        out_groups[g] = true;
        HeldOutFold(db, signatures, group, out_groups, options, one, held_out_records);
      }
      if (groups <= kMaxSubsetGroups)
        for (std::uint32_t mask = 1; mask < (1u << groups); ++mask) {
          const auto out_count = static_cast<std::size_t>(std::popcount(mask));
          if (out_count < 2 || out_count > groups / 2) continue;
          if (more.size() < out_count) more.resize(out_count);
          std::vector<bool> out_groups(groups);
          for (std::size_t g = 0; g < groups; ++g) out_groups[g] = ((mask >> g) & 1u) != 0;
          HeldOutFold(db, signatures, group, out_groups, options, more[out_count - 1], nullptr);
        }
      std::vector<std::vector<double>>& distances = one.distances;
      std::vector<int>& truth = one.truth;
      std::vector<double>& mean_z2 = one.mean_z2;
      if (distances.empty()) continue;
      // Every fold's distances for the temperature, each subset size weighing as much as
      // the leave-one-out set.
      std::vector<std::vector<double>> all_distances = distances;
      std::vector<int> all_truth = truth;
      std::vector<double> weight(distances.size(), 1.0);
      std::vector<double> all_mean_z2 = mean_z2;
      std::vector<bool> all_right = one.right;
      for (std::size_t k = 1; k < more.size(); ++k) {
        const HeldOut& h = more[k];
        if (h.distances.empty()) continue;
        const double w =
            static_cast<double>(distances.size()) / static_cast<double>(h.distances.size());
        all_distances.insert(all_distances.end(), h.distances.begin(), h.distances.end());
        all_truth.insert(all_truth.end(), h.truth.begin(), h.truth.end());
        weight.insert(weight.end(), h.distances.size(), w);
        all_mean_z2.insert(all_mean_z2.end(), h.mean_z2.begin(), h.mean_z2.end());
        all_right.insert(all_right.end(), h.right.begin(), h.right.end());
      }
      core::ConfidenceTemperature t;
      t.distance = distance;
      t.colour = use_colour;
      t.colour_weight = options.colour_weight;
      t.min_log_spread = options.min_log_spread;
      t.temperature = core::FitConfidenceTemperature(all_distances, all_truth, weight);
      t.signatures = static_cast<std::int64_t>(distances.size());
      t.held_out = held_out;
      double right = 0;
      for (std::size_t i = 0; i < distances.size(); ++i) {
        const auto& d = distances[i];
        right += std::min_element(d.begin(), d.end()) - d.begin() == truth[i];
      }
      t.held_out_accuracy = right / static_cast<double>(distances.size());
      // The reliability curve R(q) on the same folds and weights (core/surface_classifier.hpp):
      // the confidence becomes the posterior times the held-out accuracy at the signature's
      // distance from its nearest template.
      std::tie(t.reliability_mean_z2, t.reliability_right) =
          core::FitReliability(all_mean_z2, all_right, weight);
      // No logistic model (confidence_logistic) any more: on the development seed of the
      // transfer its P(right | margin, q), fitted on these folds, said 0.85 on the wrong
      // signatures and the posterior at T 0.68 (docs/templates.md, "Calibrated
      // confidence"): the held-out errors are far from every template (large q, any
      // margin), the new conditions' errors sit between two classes (small margin), which
      // the posterior reads and the fitted logistic had learnt to ignore.
      // The unknown threshold: the 99th percentile of the held-out signatures' min q.
      std::sort(mean_z2.begin(), mean_z2.end());
      t.unknown_mean_z2 = mean_z2[std::min(
          mean_z2.size() - 1, static_cast<std::size_t>(0.99 * double(mean_z2.size())))];
      out.push_back(t);
    }
  return out;
}

Evaluation Evaluate(const core::TemplateDatabase& db, const core::ClassifierOptions& options,
                    const std::vector<Signature>& signatures, const SignatureFilter& keep,
                    std::vector<ClassifiedSignature>* records) {
  core::SurfaceClassifier classifier(db, options);
  Evaluation e;
  std::vector<double> variance, colour;
  for (const Signature& s : signatures) {
    if (!keep(s)) continue;
    Features(db, s, variance, colour);
    const core::Classification c = classifier.Classify(
        variance, options.use_colour ? std::span<const double>(colour) : std::span<const double>());
    ++e.signatures;
    if (records) records->push_back(ClassifiedRecord(s, c, options));
    if (c.unknown) {
      ++e.unknown;
    } else if (c.surface == s.surface) {
      ++e.right;
      e.confidence_right += c.confidence;
    } else {
      ++e.wrong;
      e.confidence_wrong += c.confidence;
      ++e.confusions[{s.surface, c.surface}];
    }
  }
  return e;
}

}  // namespace roughscan::app
