// The engine behind `roughscan templates build` and `roughscan templates transfer`
// (docs/templates.md): template runs over a list of conditions, signatures kept with the
// condition and seed they came from, databases made from any subset of them, confidence
// temperatures and the unknown threshold fitted on held-out groups, and the accuracy of a
// database on a set of signatures.
//
// A build plan (YAML) names a base scenario and the conditions to run it in:
//   base: templates.yaml          # relative to the plan file
//   frames: 60                    # optional: frames per template run
//   seeds: [900001]               # optional: template seeds (else --seeds)
//   eval_seeds: [800001]          # transfer plans only: seeds of the signatures classified
//   mixed: templates_mixed.yaml   # transfer plans only: the mixed-condition build plan
//   conditions:
//     - {name: shade}
//     - {name: sun300, set: {lighting.sun.irradiance_w_m2: 300, sensor.laser.power_mw: 50}}
//     - {name: high_head, head_height_scale: 1.2}
//     - {name: sun600, set: {...}, seeds: [900003]}   # this condition's own template seeds
// `set` holds scenario keys as `--set` takes them; `head_height_scale` raises the camera
// (and the pan/tilt base) over the ground by that factor, the head otherwise rigid, and the
// pipeline measures with that geometry (the calibrated measurement).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "app/progress.hpp"
#include "app/scenario_loader.hpp"
#include "core/base/surface_class.hpp"
#include "core/classify/colour_cue.hpp"
#include "core/classify/surface_classifier.hpp"
#include "core/classify/template_database.hpp"

namespace roughscan::app {

struct PlanCondition {
  std::string name;
  std::vector<std::string> set;  // "key=value"
  double head_height_scale = 1.0;
  // The condition's own template seeds (empty: the plan's). Giving each condition of a
  // mixed build its own seed puts the terrain's variation into the templates at no cost.
  std::vector<std::uint64_t> seeds;
  // The condition as the database records it (set, plus head_height_scale when not 1 and
  // seeds=A,B when the condition has its own).
  core::TemplateCondition Record() const;
  // The seeds this condition runs: its own, else `plan_seeds`.
  const std::vector<std::uint64_t>& SeedsOr(const std::vector<std::uint64_t>& plan_seeds) const {
    return seeds.empty() ? plan_seeds : seeds;
  }
};

struct TemplatePlan {
  std::filesystem::path file;
  std::filesystem::path base;  // resolved against the plan's folder
  std::string frames;          // empty: the base's
  std::vector<std::uint64_t> seeds, eval_seeds;
  std::filesystem::path mixed;  // resolved; empty unless given
  std::vector<PlanCondition> conditions;
};

// Whether `file` is a plan (a YAML map with a `conditions` key) rather than a scenario.
bool IsTemplatePlan(const std::filesystem::path& file);
// Reads a plan; every fault throws InputError "FILE:LINE:COL: key 'K' ...".
TemplatePlan LoadTemplatePlan(const std::filesystem::path& file);

// One settled signature of a template run: the running averages of the window variance
// and of the noise floor per scale, and the full colour cue (NaN where not measured).
struct Signature {
  core::SurfaceClass surface = core::SurfaceClass::kUnknown;
  std::size_t seed_index = 0, condition_index = 0;  // index into the run's seeds
  std::uint64_t seed = 0;
  std::vector<double> variance_m2, floor_m2;
  std::vector<double> median_corrected_m2;  // median over the K frames of v_f - F_f
  core::ColourFeatures colour{};
};

// Runs the base scenario (with `overrides`, then the condition's settings) once per class
// and seed (the condition's own seeds, else `seeds`) on a terrain of that class alone;
// appends the signatures, tagged with `condition_index`, the seed and its index.
void CollectSignatures(const std::filesystem::path& base,
                       const std::vector<ScenarioOverride>& overrides,
                       const PlanCondition& condition, std::size_t condition_index,
                       const std::vector<core::SurfaceClass>& classes,
                       const std::vector<std::uint64_t>& seeds, FrameProgress& progress,
                       std::vector<Signature>& out);

// Which features a database compares: the roughness form and the colour features.
struct SignatureForm {
  core::RoughnessSignature roughness = core::RoughnessSignature::kCorrected;
  double roughness_floor_m2 = 1e-8;
  std::vector<std::string> colour_features;
};

// The processing header of a database for `scenario` (scales, K, stripe processing),
// version 2, with `form`; no templates yet.
core::TemplateDatabase DatabaseHeader(const Scenario& scenario, const SignatureForm& form);

using SignatureFilter = std::function<bool(const Signature&)>;

// Templates of `header` from the signatures `keep` accepts (mean and spread per feature).
core::TemplateDatabase MakeDatabase(const core::TemplateDatabase& header,
                                    const std::vector<Signature>& signatures,
                                    const SignatureFilter& keep);

// One classified signature (for studying a confidence rule offline: `templates transfer`'s
// classifications.csv): the classifier's numbers before its unknown rule.
struct ClassifiedSignature {
  core::SurfaceClass surface = core::SurfaceClass::kUnknown;  // the truth
  core::SurfaceClass nearest = core::SurfaceClass::kUnknown;  // the nearest template
  bool unknown = false;                                       // the unknown rule said so
  std::size_t condition_index = 0;
  core::SignatureDistance distance = core::SignatureDistance::kGaussian;
  bool colour = false;
  double margin = 0.0, mean_z2 = 0.0, posterior = 0.0, confidence = 0.0;
};

// Confidence temperatures and unknown thresholds, one per classifier setting, fitted
// leave one group out: group(s) in [0, groups) is the held-out unit (the condition when
// the build has several, else the seed); templates of the other groups classify it.
// With `held_out_records`, every held-out classification is appended to it.
std::vector<core::ConfidenceTemperature> FitCalibration(
    const core::TemplateDatabase& db, const std::vector<Signature>& signatures,
    const std::function<std::size_t(const Signature&)>& group, std::size_t groups,
    const std::string& held_out, const core::ClassificationConfig& cls,
    std::vector<ClassifiedSignature>* held_out_records = nullptr);

// The accuracy of a database on signatures (those `keep` accepts).
struct Evaluation {
  std::int64_t signatures = 0, right = 0, unknown = 0, wrong = 0;
  double confidence_wrong = 0.0;  // sum over the wrong (not unknown) ones
  double confidence_right = 0.0;  // sum over the right ones
  // The wrong ones by (true class, class said), e.g. rough_paper said dirt.
  std::map<std::pair<core::SurfaceClass, core::SurfaceClass>, std::int64_t> confusions;
  double accuracy() const { return signatures ? double(right) / double(signatures) : 0.0; }
  double mean_confidence_wrong() const { return wrong ? confidence_wrong / double(wrong) : 0.0; }
  double mean_confidence_right() const { return right ? confidence_right / double(right) : 0.0; }
};
// With `records`, every classification is appended to it.
Evaluation Evaluate(const core::TemplateDatabase& db, const core::ClassifierOptions& options,
                    const std::vector<Signature>& signatures, const SignatureFilter& keep,
                    std::vector<ClassifiedSignature>* records = nullptr);

}  // namespace roughscan::app
