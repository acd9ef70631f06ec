// A template database of multiscale surface signatures (the paper's §5 future work):
// per surface class, the mean and spread of y_k = ln(variance_k / 1 m^2) of the
// running-averaged multiscale variance at each scale k, and optionally of the colour cue
// (core/colour_cue.hpp), gathered from simulator runs whose seeds are disjoint from every
// evaluation seed (`roughscan templates build`, docs/templates.md).
//
// File format (OpenCV FileStorage YAML, so core reads it without new dependencies):
//   %YAML:1.0
//   ---
//   format: "roughscan-surface-templates"
//   version: 2                        # 1: raw signatures, no conditions record
//   roughness_signature: "corrected"  # (v2) "raw" ln(V) or "corrected" ln(max(V - F, floor))
//   roughness_floor_m2: 1e-8          # (v2) the floor of the corrected variance
//   conditions:                       # (v2, required) the conditions the runs were made in
//     - {name: "sun300", set: ["lighting.sun.irradiance_w_m2=300", ...], runs: 14}
//   scales_m: [0.01, ...]             # window widths the signatures were measured at
//   running_average_frames: 20        # K of the running average behind each signature
//   detrend: "ls"                     # processing.detrend used
//   extraction: "max"                 # processing.extraction used
//   stripe_signal: "red"              # processing.stripe_signal used (absent: "red")
//   reject_weak_rows: 0               # processing.reject_weak_rows used (absent: 0)
//   weak_row_confidence: 0.2          # processing.weak_row_confidence used
//   despike: "hampel"                 # processing.despike used (absent: "none"), with
//   despike_half_width_rows: 3        #   its parameters (written only when not "none")
//   despike_threshold: 3.
//   despike_floor_m: 1.2e-3
//   confidence_temperatures:          # fitted by the build (absent: none, T = 1)
//     - {distance: "gaussian", colour: 1, colour_weight: 1., min_log_spread: 0.05,
//        temperature: 40.2, signatures: 2800, held_out_accuracy: 0.997,
//        held_out: "condition", unknown_mean_z2: 31.5,
//        confidence_logistic: [a, b, c],  # (optional, older builds) calibrated confidence
//        reliability_mean_z2: [0.6, ...], reliability_right: [0.99, ...]}  # (optional) R(q)
//   colour_features: ["chroma_r", ...] # names of the colour features (empty: none)
//   built_with: "roughscan templates build ..."  # provenance
//   seeds: [900001, ...]              # every seed used; evaluation must avoid them
//   templates:
//     - class: "smooth"               # core::SurfaceClassName
//       runs: 4                       # template runs (one per seed)
//       signatures: 880               # settled running-averaged signatures averaged
//       ln_variance_mean: [...]       # per scale, mean of y_k
//       ln_variance_std: [...]        # per scale, standard deviation of y_k
//       ln_variance_common_std: 0.2   # (optional) spread of a run's common offset
//       colour_mean: [...]            # per colour feature (may be empty)
//       colour_std: [...]
// A value no signature measured is written as .Nan. Unknown classes, a wrong format or
// version, lists whose lengths disagree with scales_m / colour_features, unknown colour
// feature names, unknown keys, and a version-2 file without its conditions are errors.
#pragma once

#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/base/choice.hpp"
#include "core/base/surface_class.hpp"
#include "core/classify/classification_config.hpp"

namespace roughscan::core {

// Variances below this are clamped before the logarithm (a 1 um standard deviation: far
// below the 1.2 mm/px stripe resolution, so only exact zeros meet it).
inline constexpr double kSignatureVarianceFloor_m2 = 1e-12;

// y = ln(max(variance, floor) / 1 m^2); NaN stays NaN.
double LogVariance(double variance_m2);

// What the roughness features of a signature are (docs/templates.md, "Signatures"):
//   raw        the running-averaged window variance V_k (the paper's; version-1 files)
//   corrected  V_k - F_k, F_k the running-averaged noise floor of the same frames
//              (core/measure/noise_floor.hpp), clamped below at roughness_floor_m2: the
//              light's shot noise lifts V at the small scales, and F removes that lift.
//   corrected-median  the median over the K frames of v_f - F_f, clamped the same way: a
//              few spoiled frames (an edge, an occlusion) do not move it.
enum class RoughnessSignature { kRaw, kCorrected, kCorrectedMedian };
inline constexpr ChoiceTable<RoughnessSignature, 3> kRoughnessSignatureNames{
    {{RoughnessSignature::kRaw, "raw"},
     {RoughnessSignature::kCorrected, "corrected"},
     {RoughnessSignature::kCorrectedMedian, "corrected-median"}}};
constexpr const auto& ChoiceNames(RoughnessSignature) { return kRoughnessSignatureNames; }

// The variance a signature compares, per scale: `variance_m2` itself (raw) or
// max(variance - floor, roughness_floor_m2) (corrected; a NaN floor counts as 0; for
// corrected-median the caller passes the median of v_f - F_f and no floor). NaN
// variances stay NaN. All spans have one value per scale.
void SignatureVariances(RoughnessSignature kind, double roughness_floor_m2,
                        std::span<const double> variance_m2,
                        std::span<const double> floor_variance_m2, std::span<double> out);

// The last K measured frames of a signature: per frame and scale the window variance v_f
// and the noise floor F_f, so that the signature can be formed from the same frames as the
// pipeline's K-frame running average of V (a NaN is skipped per scale).
class SignatureWindow {
 public:
  // A scale enters the median signature when at least this fraction of the frames held
  // measured it (see MedianCorrected).
  static constexpr double kMinMeasuredFrameFraction = 0.5;

  SignatureWindow(int frames, std::size_t scales) : frames_(frames), scales_(scales) {}
  // One measured frame (`floor_m2` empty: no floor, counted as NaN).
  void Add(std::span<const double> variance_m2, std::span<const double> floor_m2);
  // Mean floor per scale into `out` (resized to the scales); NaN where no frame had one.
  void MeanFloor(std::vector<double>& out) const;
  // Median over the frames of v_f - F_f per scale (a NaN floor counts as 0), unclamped;
  // NaN where fewer than half of the frames held (kMinMeasuredFrameFraction) measured the
  // scale. Robust to the few frames of a window that an edge or an occlusion spoils (their
  // variance is one to two orders above the rest). Why the half: a frame measures a scale
  // only where its profile has a window with 80 % of its rows (docs/design.md §5); on a
  // profile broken into short runs (grass in low sun: the blades hide the line on 64 % of
  // the rows and the hidden rows give no centre) the 20 and 30 mm windows are measured on
  // 29 % and 9 % of the frames, only on the frames where the line happened to run unbroken,
  // and the median of those few is a biased sample of the surface (grass measured on its
  // least hidden stretches reads like mulch; docs/templates.md, "Low sun: grass").
  void MedianCorrected(std::vector<double>& out) const;

 private:
  int frames_;
  std::size_t scales_;
  std::deque<std::vector<double>> variance_, floor_;
  mutable std::vector<double> scratch_;
};

// One condition a database was built in: a name and the scenario settings ("key=value",
// as `--set` takes them) applied on top of the base, and the template runs made in it.
struct TemplateCondition {
  std::string name;
  std::vector<std::string> set;
  std::int64_t runs = 0;
  bool operator==(const TemplateCondition&) const = default;
};

struct SurfaceTemplate {
  SurfaceClass surface = SurfaceClass::kUnknown;
  std::int64_t runs = 0;
  std::int64_t signatures = 0;
  std::vector<double> ln_variance_mean;  // per scale (NaN: no signature measured it)
  std::vector<double> ln_variance_std;   // per scale (within a run when common std > 0)
  std::vector<double> colour_mean;       // per colour feature
  std::vector<double> colour_std;
  // The spread of a run's common offset in y (the same at every scale: a terrain a little
  // rougher or smoother than the average of its class, a condition that lifts every scale
  // alike); 0: none (ln_variance_std then holds all of the spread). The classifier's
  // covariance per class is diag(ln_variance_std^2) + ln_variance_common_std^2 * 1 1^T.
  double ln_variance_common_std = 0.0;
};

// The temperature T of the classifier's confidence p_c = exp(-D_c / 2T) / sum_j exp(-D_j / 2T)
// for one classifier setting, fitted by `roughscan templates build` on the template seeds
// themselves, leave one seed out (core/surface_classifier.hpp, FitConfidenceTemperature).
struct ConfidenceTemperature {
  SignatureDistance distance = SignatureDistance::kGaussian;
  bool colour = false;
  double colour_weight = 1.0;
  double min_log_spread = 0.05;
  double temperature = 1.0;
  std::int64_t signatures = 0;     // held-out signatures it was fitted on
  double held_out_accuracy = 0.0;  // their accuracy (templates of the other seeds)
  // What was held out: "seed" (one seed at a time) or "condition" (one condition at a
  // time, templates of the others: the confidence holds for conditions not built in).
  std::string held_out = "seed";
  // The unknown rule's threshold on the nearest template's mean squared z-score (0: no
  // rule): the 99th percentile of the held-out signatures' values.
  double unknown_mean_z2 = 0.0;
  // The calibrated confidence (core/surface_classifier.hpp, ConfidenceModel): logistic
  // coefficients {a, b, c} of P(right | margin, q) fitted on the held-out signatures, or
  // empty (the confidence is then the posterior at `temperature`).
  std::vector<double> confidence_logistic{};
  // The reliability curve R(q) (core/surface_classifier.hpp, ReliabilityAt): on the
  // held-out signatures, the fraction whose nearest template was right, as a non-increasing
  // step function of their min q: R = reliability_right[i] for q up to
  // reliability_mean_z2[i] (increasing), the last value beyond. Empty: no curve (the
  // confidence is the posterior at `temperature`, as in files written before it).
  std::vector<double> reliability_mean_z2{};
  std::vector<double> reliability_right{};
};

struct TemplateDatabase {
  int version = 1;
  std::vector<double> scales_m;
  int running_average_frames = 20;
  std::string detrend = "ls";
  std::string extraction = "max";
  // Files written before these were recorded were all built with the red channel and
  // without weak-row rejection, so those are the defaults when a file lacks the keys.
  std::string stripe_signal = "red";
  bool reject_weak_rows = false;
  double weak_row_confidence = 0.2;
  std::string despike = "none";
  int despike_half_width_rows = 3;
  double despike_threshold = 3.0;
  double despike_floor_m = 0.0012;
  RoughnessSignature roughness_signature = RoughnessSignature::kRaw;
  double roughness_floor_m2 = 1e-8;
  std::vector<TemplateCondition> conditions;  // required from version 2
  std::vector<ConfidenceTemperature> confidence_temperatures;
  std::vector<std::string> colour_features;
  std::string built_with;
  std::vector<std::uint64_t> seeds;
  std::vector<SurfaceTemplate> templates;

  // The template of `surface`, or null.
  const SurfaceTemplate* Find(SurfaceClass surface) const;
  bool has_colour() const { return !colour_features.empty(); }
  // The database's colour features picked out of a full measured cue (ColourFeatures
  // order, core/colour_cue.hpp) into `out` (resized to colour_features).
  void SelectColour(std::span<const double> all, std::vector<double>& out) const;
  // Structural checks (sizes agree, classes known and unique, spreads >= 0); throws
  // TemplateDatabaseError naming `origin` and the template at fault.
  void Validate(const std::string& origin) const;
};

// A malformed or inconsistent template file: the message names the file and the key.
class TemplateDatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

TemplateDatabase LoadTemplateDatabase(const std::filesystem::path& file);
// Writes atomically enough for a data file: to `file`.tmp, then renamed over `file`.
void SaveTemplateDatabase(const TemplateDatabase& database, const std::filesystem::path& file);

// Gathers signatures per class and turns them into templates: mean and (sample) standard
// deviation of each feature over the signatures where it is finite.
class TemplateAccumulator {
 public:
  TemplateAccumulator(std::vector<double> scales_m, std::size_t colour_features);

  // `variance_m2` per scale (NaN: missing), `colour` per colour feature (empty when the
  // accumulator has no colour features), `run` the template run the signature came from
  // (-1: not known). Throws std::invalid_argument on a size mismatch.
  void Add(SurfaceClass surface, std::span<const double> variance_m2,
           std::span<const double> colour, std::int64_t run = -1);
  // Counts one template run for `surface` (the file records runs per class).
  void CountRun(SurfaceClass surface);

  std::int64_t signatures(SurfaceClass surface) const;
  // Templates in the order of kMeasurableClasses (classes without signatures left out).
  // A class whose signatures name two or more runs gets the common-offset model: o_r, the
  // mean over run r's signatures and scales of y - mu, per run; ln_variance_common_std the
  // sample std of o_r over the runs (each run weighs the same); ln_variance_std the sample
  // std per scale of y - mu - o_r (what is left within runs and across scales).
  std::vector<SurfaceTemplate> Finish() const;

 private:
  struct Moments {
    std::vector<double> sum, sum_sq;
    std::vector<std::int64_t> count;
  };
  struct ClassData {
    Moments shape, colour;
    std::int64_t runs = 0, signatures = 0;
    std::vector<std::vector<double>> y;  // ln variance per signature (runs known)
    std::vector<std::int64_t> run;
  };
  ClassData& Data(SurfaceClass surface);
  std::vector<double> scales_m_;
  std::size_t colour_features_;
  std::map<SurfaceClass, ClassData> data_;
};

}  // namespace roughscan::core
