#include "app/experiments.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <limits>
#include <map>
#include <span>
#include <stdexcept>


#include "app/figure_frame.hpp"
#include "app/verbs.hpp"
#include "core/base/math.hpp"
#include "core/base/median.hpp"
#include "core/base/surface_class.hpp"
#include "core/classify/change_point.hpp"
#include "core/measure/line_fit.hpp"
#include "core/measure/running_average.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;
using core::kNaN;  // core/base/math.hpp

// Index of `scale_m` in `scales_m` (relative tolerance 1e-9), or -1.
int ScaleIndex(const std::vector<double>& scales_m, double scale_m) {
  for (std::size_t k = 0; k < scales_m.size(); ++k)
    if (std::abs(scales_m[k] - scale_m) <= 1e-9 * std::max(1.0, scale_m))
      return static_cast<int>(k);
  return -1;
}

std::string NumberList(const std::vector<double>& v) {
  std::string out = "[";
  char buf[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%g", i ? ", " : "", v[i]);
    out += buf;
  }
  return out + "]";
}

// Index of a class among the seven measurable ones, or -1.
int MeasurableIndex(core::SurfaceClass c) {
  for (std::size_t i = 0; i < core::kMeasurableClasses.size(); ++i)
    if (core::kMeasurableClasses[i] == c) return static_cast<int>(i);
  return -1;
}

int MeasurableIndex(const std::string& name) {
  const auto c = core::ParseSurfaceClass(name);
  return c ? MeasurableIndex(*c) : -1;
}

double At(const std::vector<double>& v, std::size_t k) { return k < v.size() ? v[k] : kNaN; }

// Residuals from the least-squares line z = a + b x through the finite pairs (core's
// FitLine); NaN elsewhere, and everywhere when the pairs define no line.
std::vector<double> Detrend(const std::vector<double>& x, const std::vector<double>& z) {
  std::vector<double> out(x.size(), kNaN), scratch;
  const core::LineFit fit = core::FitLine(x, z, core::Detrend::kLeastSquares, scratch);
  if (!fit.ok) return out;
  for (std::size_t i = 0; i < x.size() && i < z.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(z[i])) out[i] = z[i] - (fit.a + fit.b * x[i]);
  return out;
}

// Trailing mean over the last K finite values (core's running average; NaN entries are
// skipped, as unmeasured frames are by the pipeline's running average, and stay NaN).
std::vector<double> RunningMean(const std::vector<double>& v, int k) {
  std::vector<double> out(v.size(), kNaN);
  core::RunningAverage average(k, 1);
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) continue;
    average.Add(std::span<const double>(&v[i], 1));
    average.Mean(std::span<double>(&out[i], 1));
  }
  return out;
}

void WriteImage(const fs::path& path, const cv::Mat& image) { WritePngFile(path.string(), image); }

std::string CsvCell(double v) {
  if (!std::isfinite(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

bool MeasureFrameColour(const cv::Mat& bgr, const std::vector<cv::Rect>& stripe_windows,
                        core::ColourFeatures& out) {
  int begin = 0, end = 0;
  for (std::size_t i = 0; i < stripe_windows.size(); ++i) {
    const cv::Rect& w = stripe_windows[i];
    begin = i == 0 ? w.x : std::min(begin, w.x);
    end = i == 0 ? w.x + w.width : std::max(end, w.x + w.width);
  }
  return core::MeasureColourCue(bgr, begin, end, out);
}

void ColourAverage::Add(const core::ColourFeatures& features) {
  // A frame without any cue is skipped (behind a band-pass filter only the texture is).
  if (std::none_of(features.begin(), features.end(), [](double v) { return std::isfinite(v); }))
    return;
  history_.push_back(features);
  while (static_cast<int>(history_.size()) > frames_) history_.pop_front();
}

bool ColourAverage::Mean(core::ColourFeatures& out) const {
  out.fill(kNaN);
  if (history_.empty()) return false;
  out.fill(0.0);
  for (const auto& f : history_)
    for (std::size_t j = 0; j < out.size(); ++j) out[j] += f[j];
  for (double& v : out) v /= static_cast<double>(history_.size());
  return true;
}

ExperimentRecorder::ExperimentRecorder(const Scenario& scenario,
                                       std::vector<cv::Rect> stripe_windows,
                                       const sim::TruthSource* truth)
    : scenario_(scenario),
      truth_(truth),
      windows_(std::move(stripe_windows)),
      colour_average_(scenario.processing.running_average_frames),
      window_(scenario.processing.running_average_frames, scenario.processing.scales_m.size()) {
  const auto& exp = scenario_.experiment;
  if (exp.edges > 0 && ScaleIndex(scenario_.processing.scales_m, exp.edge_scale_m) < 0)
    throw InputError(scenario_.source.Where("experiment.edge_scale_m") +
                     ": key 'experiment.edge_scale_m' must be one of processing.scales_m " +
                     NumberList(scenario_.processing.scales_m) + ", got " +
                     NumberList({exp.edge_scale_m}));

  const auto& cls = scenario_.classification;
  if (!cls.enabled) return;
  templates_path_ = cls.templates;
  core::TemplateDatabase db;
  try {
    db = core::LoadTemplateDatabase(templates_path_);
  } catch (const core::TemplateDatabaseError& e) {
    throw InputError(scenario_.source.Where("classification.templates") + ": " + e.what());
  }
  // The templates must describe the same measurement: the same scales.
  const auto& scales = scenario_.processing.scales_m;
  bool same = db.scales_m.size() == scales.size();
  for (std::size_t k = 0; same && k < scales.size(); ++k)
    same = ScaleIndex(db.scales_m, scales[k]) == static_cast<int>(k);
  if (!same)
    throw InputError(scenario_.source.Where("processing.scales_m") + ": templates " +
                     templates_path_.string() + " were built for scales_m " + NumberList(db.scales_m) +
                     " but processing.scales_m is " + NumberList(scales) +
                     "; rebuild them with `roughscan templates build`");
  // ... and the same stripe processing: a signature measured with another stripe signal,
  // extraction, detrender or row rejection has another measurement floor (docs/templates.md).
  const auto& proc = scenario_.processing;
  const auto differs = [&](const std::string& key, const std::string& built,
                           const std::string& run) {
    if (built == run) return;
    throw InputError(scenario_.source.Where("processing." + key) + ": templates " +
                     templates_path_.string() + " were built with processing." + key + " '" +
                     built + "' but this run has '" + run +
                     "'; use a database built with the run's processing (docs/templates.md)");
  };
  const auto yes_no = [](bool b) { return std::string(b ? "true" : "false"); };
  const auto name = [](auto choice) { return std::string(core::ChoiceName(choice)); };
  differs("stripe_signal", db.stripe_signal, name(proc.stripe_signal));
  differs("extraction", db.extraction, name(proc.extraction));
  differs("detrend", db.detrend, name(proc.detrend));
  differs("reject_weak_rows", yes_no(db.reject_weak_rows), yes_no(proc.reject_weak_rows));
  differs("despike", db.despike, name(proc.despike));
  if (proc.despike != core::Despike::kNone) {
    differs("despike_half_width_rows", std::to_string(db.despike_half_width_rows),
            std::to_string(proc.despike_half_width_rows));
    differs("despike_threshold", NumberList({db.despike_threshold}),
            NumberList({proc.despike_threshold}));
    differs("despike_floor_m", NumberList({db.despike_floor_m}), NumberList({proc.despike_floor_m}));
  }
  // ... and signatures averaged over as many frames: a K-frame average's spread shrinks
  // with K, so templates of another K misjudge every distance.
  if (db.running_average_frames != proc.running_average_frames)
    throw InputError(scenario_.source.Where("processing.running_average_frames") + ": templates " +
                     templates_path_.string() + " were built with running_average_frames " +
                     std::to_string(db.running_average_frames) +
                     " but processing.running_average_frames is " +
                     std::to_string(proc.running_average_frames) + "; set it to " +
                     std::to_string(db.running_average_frames) +
                     " or rebuild the templates with `roughscan templates build`");
  if (proc.reject_weak_rows)
    differs("weak_row_confidence", NumberList({db.weak_row_confidence}),
            NumberList({proc.weak_row_confidence}));
  // Evaluation on a template seed would score the templates against themselves.
  if (std::find(db.seeds.begin(), db.seeds.end(), scenario_.seed) != db.seeds.end())
    throw InputError(scenario_.source.Where("seed") + ": seed " + std::to_string(scenario_.seed) +
                     " was used to build the templates " + templates_path_.string() +
                     "; evaluate on a seed they were not built from");
  const core::ClassifierOptions options = core::ClassifierOptions::FromConfig(cls);
  try {
    classifier_ = std::make_unique<core::SurfaceClassifier>(db, options);
    if (db.has_colour()) {
      core::ClassifierOptions other = options;
      other.use_colour = !options.use_colour;
      alternative_ = std::make_unique<core::SurfaceClassifier>(db, other);
    }
  } catch (const std::invalid_argument& e) {
    throw InputError(scenario_.source.Where("classification.colour") + ": " + e.what() + " (" +
                     templates_path_.string() + ")");
  }
}

ExperimentRecorder::~ExperimentRecorder() = default;

void ExperimentRecorder::OnFrame(const core::Frame& frame, const core::FrameResult* measured,
                                 const core::FrameTiming& /*timing*/) {
  if (!measured) return;
  const core::FrameResult& result = *measured;
  const std::int64_t call = static_cast<std::int64_t>(classes_.size());
  FrameClass fc;
  if (classifier_) {
    // The colour cue, averaged over the same measured frames as the roughness; only
    // offered to the classifier when the database has colour statistics to compare it
    // with (a shape-only database classifies on the roughness alone).
    const core::TemplateDatabase& db = classifier_->database();
    const bool database_colour = db.has_colour();
    core::ColourFeatures colour;
    if (database_colour && result.has_measurement &&
        MeasureFrameColour(frame.bgr, windows_, colour))
      colour_average_.Add(colour);
    core::ColourFeatures mean;
    const bool has_colour = database_colour && colour_average_.Mean(mean);
    if (has_colour) db.SelectColour(mean, colour_selected_);
    const std::span<const double> colour_span =
        has_colour ? std::span<const double>(colour_selected_) : std::span<const double>();
    // The roughness features as the database's signatures were measured (docs/templates.md).
    if (result.has_measurement)
      window_.Add(result.instant_variance_m2, result.noise_floor_variance_m2);
    window_.MeanFloor(floor_mean_);
    const bool median = db.roughness_signature == core::RoughnessSignature::kCorrectedMedian;
    if (median) window_.MedianCorrected(median_);
    signature_.resize(result.average_variance_m2.size());
    core::SignatureVariances(db.roughness_signature, db.roughness_floor_m2,
                             median ? median_ : result.average_variance_m2, floor_mean_,
                             signature_);
    const core::Classification c = classifier_->Classify(signature_, colour_span);
    fc.primary = c.surface;
    fc.confidence = c.confidence;
    fc.classified = c.features > 0;
    fc.unknown = c.unknown;
    if (alternative_) fc.alternative = alternative_->Classify(signature_, colour_span).surface;
  }
  classes_.push_back(fc);

  // Fig. 2: the stages of the chosen frame (or the first measured one after it), with the
  // pipeline's own difference image (its debug view), the image the extractor searched.
  const std::int64_t want = scenario_.experiment.stages_frame;
  if (want < 0 || stages_.captured) return;
  if (call >= want && result.has_measurement && !previous_bgr_.empty() &&
      !result.profiles.empty() && !windows_.empty() && std::isfinite(result.motion_px)) {
    if (!result.debug || !result.debug->differenced || result.debug->difference.empty())
      throw std::logic_error("stages_frame needs the pipeline's debug view (PipelineOptions)");
    Stages& s = stages_;
    s.frame = call;
    s.window = windows_[0];
    previous_bgr_.copyTo(s.previous_bgr);
    frame.bgr.copyTo(s.current_bgr);
    result.debug->difference[0].copyTo(s.difference);
    s.profile = result.profiles[0];
    s.motion_px = result.motion_px;
    s.true_height_m.assign(s.profile.lateral_m.size(), kNaN);
    if (truth_) truth_->TrueProfile(0, s.profile.lateral_m, s.true_height_m);
    s.captured = true;
    return;
  }
  frame.bgr.copyTo(previous_bgr_);
}

void ExperimentRecorder::Annotate(std::vector<eval::FrameScore>& frames) const {
  if (!classifier_) return;
  for (std::size_t i = 0; i < frames.size() && i < classes_.size(); ++i) {
    frames[i].est_class = std::string(core::SurfaceClassName(classes_[i].primary));
    frames[i].class_confidence = classes_[i].classified ? classes_[i].confidence : kNaN;
  }
}

void ExperimentRecorder::AddToReport(const std::vector<eval::FrameScore>& frames,
                                     const fs::path& out_dir, Json& report) const {
  if (classifier_) report["classification"] = ClassificationSection(frames);
  if (scenario_.experiment.survey) report["survey"] = SurveySection(frames);
  if (scenario_.experiment.edges > 0) report["boundary"] = BoundarySection(frames);
  if (scenario_.experiment.stages_frame >= 0) report["stages"] = StagesSection(out_dir);
}

Json ExperimentRecorder::ClassificationSection(const std::vector<eval::FrameScore>& frames) const {
  constexpr int kClasses = static_cast<int>(core::kMeasurableClasses.size());
  const int k = scenario_.processing.running_average_frames;
  // confusion[true][est], est column kClasses = unknown.
  std::vector<std::vector<std::int64_t>> confusion(kClasses,
                                                   std::vector<std::int64_t>(kClasses + 1));
  std::vector<std::int64_t> alt_right(kClasses), alt_total(kClasses);
  std::int64_t settled = 0, right = 0, all = 0, all_right = 0, alt_all_right = 0;
  double conf_right = 0, conf_wrong = 0;
  std::int64_t n_conf_right = 0, n_conf_wrong = 0, unknown = 0;
  std::deque<int> window;  // true classes of the last K measured frames
  for (std::size_t i = 0; i < frames.size() && i < classes_.size(); ++i) {
    const int t = MeasurableIndex(frames[i].true_class);
    if (frames[i].has_measurement) {
      window.push_back(t);
      if (static_cast<int>(window.size()) > k) window.pop_front();
    }
    if (t < 0 || !classes_[i].classified) {
      if (t >= 0) ++all;
      continue;
    }
    const int e = MeasurableIndex(classes_[i].primary);
    ++all;
    all_right += e == t;
    alt_all_right += MeasurableIndex(classes_[i].alternative) == t;
    const bool is_settled =
        static_cast<int>(window.size()) == k &&
        std::all_of(window.begin(), window.end(), [t](int c) { return c == t; });
    if (!is_settled) continue;
    ++settled;
    ++confusion[t][e < 0 ? kClasses : e];
    right += e == t;
    ++alt_total[t];
    alt_right[t] += MeasurableIndex(classes_[i].alternative) == t;
    if (classes_[i].unknown) {
      ++unknown;  // said unknown: wrong, but claims no class (no confidence counted)
    } else if (e == t) {
      conf_right += classes_[i].confidence;
      ++n_conf_right;
    } else {
      conf_wrong += classes_[i].confidence;
      ++n_conf_wrong;
    }
  }
  const auto ratio = [](double a, double b) { return b > 0 ? JsonNumber(a / b) : Json(nullptr); };
  Json classes = Json::array(), columns = Json::array(), matrix = Json::array();
  Json recall = Json::object(), alt_recall = Json::object();
  std::int64_t alt_settled_right = 0;
  for (int c = 0; c < kClasses; ++c) {
    const std::string name(core::SurfaceClassName(core::kMeasurableClasses[c]));
    classes.push_back(name);
    columns.push_back(name);
    matrix.push_back(confusion[c]);
    std::int64_t row = 0;
    for (auto v : confusion[c]) row += v;
    recall[name] = ratio(static_cast<double>(confusion[c][c]), static_cast<double>(row));
    alt_recall[name] = ratio(static_cast<double>(alt_right[c]), static_cast<double>(alt_total[c]));
    alt_settled_right += alt_right[c];
  }
  columns.push_back("unknown");
  const auto& opts = classifier_->options();
  Json section = {
      {"templates", templates_path_.string()},
      {"distance", std::string(core::ChoiceName(opts.distance))},
      {"colour", opts.use_colour},
      {"running_average_frames", k},
      {"scoring", "frames whose running average holds K measured frames, all of the true class"},
      {"accuracy", ratio(static_cast<double>(right), static_cast<double>(settled))},
      {"frames_scored", settled},
      {"unknown_frames", unknown},
      {"unknown_mean_z2", JsonNumber(classifier_->unknown_mean_z2())},
      {"accuracy_all_frames", ratio(static_cast<double>(all_right), static_cast<double>(all))},
      {"frames_with_class", all},
      {"classes", classes},
      {"confusion_columns", columns},
      {"confusion", matrix},
      {"recall", recall},
      {"confidence_temperature", JsonNumber(classifier_->temperature())},
      {"confidence_calibrated", classifier_->calibrated()},
      {"confidence_model", !classifier_->confidence_logistic().empty()   ? "logistic"
                           : !classifier_->reliability_mean_z2().empty() ? "posterior-reliability"
                                                                         : "posterior"},
      {"mean_confidence",
       ratio(conf_right + conf_wrong, static_cast<double>(n_conf_right + n_conf_wrong))},
      {"mean_confidence_correct", ratio(conf_right, static_cast<double>(n_conf_right))},
      {"mean_confidence_wrong", ratio(conf_wrong, static_cast<double>(n_conf_wrong))},
  };
  if (alternative_)
    section["alternative"] = {
        {"colour", !opts.use_colour},
        {"accuracy", ratio(static_cast<double>(alt_settled_right), static_cast<double>(settled))},
        {"accuracy_all_frames",
         ratio(static_cast<double>(alt_all_right), static_cast<double>(all))},
        {"recall", alt_recall},
    };
  return section;
}

Json ExperimentRecorder::SurveySection(const std::vector<eval::FrameScore>& frames) const {
  const auto& scales = scenario_.processing.scales_m;
  const std::size_t n = scales.size();
  // Per class met and scale, the paired per-frame variances (measured, true); measured
  // alone where the truth has none.
  struct Values {
    std::vector<std::vector<double>> est, tru, est_only;
    std::int64_t frames = 0;
  };
  std::map<int, Values> values;
  for (const auto& f : frames) {
    const int c = MeasurableIndex(f.true_class);
    if (c < 0 || !f.has_measurement) continue;
    auto [it, inserted] = values.try_emplace(c);
    Values& v = it->second;
    if (inserted) v.est.resize(n), v.tru.resize(n), v.est_only.resize(n);
    ++v.frames;
    for (std::size_t k = 0; k < n; ++k) {
      const double e = At(f.est_variance_m2, k), t = At(f.true_variance_m2, k);
      if (!std::isfinite(e)) continue;
      v.est_only[k].push_back(e);
      if (std::isfinite(t)) {
        v.est[k].push_back(e);
        v.tru[k].push_back(t);
      }
    }
  }
  // Two frame statistics per scale, each the std (sqrt of a variance):
  //   mean    the paper's 240-frame average, sqrt(mean of the per-frame variances)
  //   median  sqrt(median of the per-frame variances): the typical frame, robust to the
  //           few frames whose stripe is hidden over a run of rows (docs/experiments.md)
  // With truth both are taken over the paired frames, measured and true alike.
  const auto mean_of = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return v.empty() ? kNaN : sum / static_cast<double>(v.size());
  };
  const auto median_of = [](std::vector<double> v) {
    return v.empty() ? kNaN : core::MedianInPlace(v.data(), v.size());
  };
  // Log-log slope over the three smallest scales (least squares): steep for coarse
  // gravel, whose rocks are smooth at small scales. Raw sums kept (not core::FitLine,
  // whose centred sums move the reported slopes in the 13th-16th digit).
  const auto small_scale_slope = [&](const std::vector<double>& std_m) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0;
    for (std::size_t k = 0; k < std::min<std::size_t>(3, n); ++k)
      if (std::isfinite(std_m[k]) && std_m[k] > 0) {
        const double x = std::log(scales[k]), y = std::log(std_m[k]);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        m += 1;
      }
    return m >= 2 ? (m * sxy - sx * sy) / (m * sxx - sx * sx) : kNaN;
  };
  // Separation: for each pair of classes the largest |ln(std_a / std_b)| over the scales;
  // the least separated pair is reported.
  const auto least_separated = [&](const std::vector<std::vector<double>>& est_std,
                                   const std::vector<std::string>& names, std::string& pair) {
    double min_sep = kNaN;
    for (std::size_t a = 0; a < est_std.size(); ++a)
      for (std::size_t b = a + 1; b < est_std.size(); ++b) {
        double sep = 0;
        for (std::size_t k = 0; k < n; ++k)
          if (est_std[a][k] > 0 && est_std[b][k] > 0)
            sep = std::max(sep, std::abs(std::log(est_std[a][k] / est_std[b][k])));
        if (!(sep >= min_sep)) {
          min_sep = sep;
          pair = names[a] + "/" + names[b];
        }
      }
    return min_sep;
  };

  Json classes = Json::array(), counts = Json::array();
  struct Statistic {
    Json est = Json::array(), tru = Json::array(), slope = Json::array(),
         true_slope = Json::array();
    std::vector<std::vector<double>> est_std;
  } mean_stat, median_stat;
  std::vector<std::string> names;
  for (auto& [c, v] : values) {
    names.emplace_back(core::SurfaceClassName(core::kMeasurableClasses[c]));
    classes.push_back(names.back());
    counts.push_back(v.frames);
    for (Statistic* st : {&mean_stat, &median_stat}) {
      const bool mean = st == &mean_stat;
      std::vector<double> e(n, kNaN), t(n, kNaN);
      for (std::size_t k = 0; k < n; ++k) {
        const std::vector<double>& est = v.est[k].empty() ? v.est_only[k] : v.est[k];
        e[k] = std::sqrt(mean ? mean_of(est) : median_of(est));
        if (!v.tru[k].empty()) t[k] = std::sqrt(mean ? mean_of(v.tru[k]) : median_of(v.tru[k]));
      }
      st->est.push_back(JsonNumbers(e));
      st->tru.push_back(JsonNumbers(t));
      st->slope.push_back(JsonNumber(small_scale_slope(e)));
      st->true_slope.push_back(JsonNumber(small_scale_slope(t)));
      st->est_std.push_back(e);
    }
  }
  std::string pair, median_pair;
  const double min_sep = least_separated(mean_stat.est_std, names, pair);
  const double median_sep = least_separated(median_stat.est_std, names, median_pair);
  return {{"classes", classes},
          {"frames", counts},
          {"scales_m", JsonNumbers(scales)},
          {"statistic", "sqrt of the mean of the per-frame variances (the paper's frame average)"},
          {"estimated_std_m", mean_stat.est},
          {"true_std_m", mean_stat.tru},
          {"small_scale_log_slope", mean_stat.slope},
          {"true_small_scale_log_slope", mean_stat.true_slope},
          {"least_separated_pair", pair},
          {"least_separated_max_log_ratio", JsonNumber(min_sep)},
          {"median_frame",
           {{"statistic", "sqrt of the median of the per-frame variances (the typical frame)"},
            {"estimated_std_m", median_stat.est},
            {"true_std_m", median_stat.tru},
            {"small_scale_log_slope", median_stat.slope},
            {"true_small_scale_log_slope", median_stat.true_slope},
            {"least_separated_pair", median_pair},
            {"least_separated_max_log_ratio", JsonNumber(median_sep)}}}};
}

Json ExperimentRecorder::BoundarySection(const std::vector<eval::FrameScore>& frames) const {
  const auto& exp = scenario_.experiment;
  const std::size_t k =
      static_cast<std::size_t>(ScaleIndex(scenario_.processing.scales_m, exp.edge_scale_m));
  const int window = scenario_.processing.running_average_frames;
  std::vector<double> d, inst, avg, tru;
  std::vector<int> label;
  for (const auto& f : frames) {
    d.push_back(f.distance_m);
    inst.push_back(f.has_measurement ? At(f.est_variance_m2, k) : kNaN);
    avg.push_back(At(f.avg_variance_m2, k));
    tru.push_back(At(f.true_variance_m2, k));
    const auto c = core::ParseSurfaceClass(f.true_class);
    label.push_back(c && *c != core::SurfaceClass::kUnknown ? static_cast<int>(*c) : -1);
  }
  const std::vector<double> true_edges = core::LabelEdges(d, label);
  // The rule: a step of E edges seen through the K-frame running average, fitted by least
  // squares to the measured running-averaged variance (the curve of Fig. 4 itself).
  const core::ChangePointResult est =
      core::LocateChangePoints(d, avg, {.edges = exp.edges, .running_average_frames = window});
  // Beside it: a step fit to ln of the per-frame variances (session 1's rule), and the
  // averaged model on the true variance's running average over the same measured frames.
  const core::ChangePointResult per_frame =
      core::LocateChangePoints(d, inst, {.edges = exp.edges, .log_values = true});
  std::vector<double> tru_measured(tru.size(), kNaN);
  for (std::size_t i = 0; i < tru.size(); ++i)
    if (std::isfinite(inst[i])) tru_measured[i] = tru[i];
  const core::ChangePointResult on_truth = core::LocateChangePoints(
      d, RunningMean(tru_measured, window), {.edges = exp.edges, .running_average_frames = window});

  const auto errors = [&](const core::ChangePointResult& r) {
    Json e = Json::array();
    for (std::size_t i = 0; i < true_edges.size(); ++i)
      e.push_back(r.found && i < r.edge_m.size() ? JsonNumber(r.edge_m[i] - true_edges[i])
                                                 : Json(nullptr));
    return e;
  };
  double max_abs = 0;
  bool all_found = est.found && !true_edges.empty() && est.edge_m.size() == true_edges.size();
  for (std::size_t i = 0; all_found && i < true_edges.size(); ++i)
    max_abs = std::max(max_abs, std::abs(est.edge_m[i] - true_edges[i]));
  Json levels = Json::array();
  for (double l : est.level) levels.push_back(JsonNumber(l > 0 ? std::sqrt(l) : kNaN));
  return {{"scale_m", exp.edge_scale_m},
          {"rule",
           "least-squares fit of an E-edge step seen through the K-frame running average to "
           "the running-averaged variance at scale_m, core/change_point.hpp"},
          {"true_edges_m", JsonNumbers(true_edges)},
          {"estimated_edges_m", JsonNumbers(est.edge_m)},
          {"edge_error_m", errors(est)},
          {"max_abs_edge_error_m", all_found ? JsonNumber(max_abs) : Json(nullptr)},
          {"tolerance_m", exp.edge_tolerance_m},
          {"within_tolerance", all_found && max_abs <= exp.edge_tolerance_m},
          {"segment_std_m", levels},
          {"per_frame_log_fit",
           {{"edges_m", JsonNumbers(per_frame.edge_m)}, {"edge_error_m", errors(per_frame)}}},
          {"true_curve",
           {{"edges_m", JsonNumbers(on_truth.edge_m)}, {"edge_error_m", errors(on_truth)}}}};
}

Json ExperimentRecorder::StagesSection(const fs::path& out_dir) const {
  if (!stages_.captured)
    return {{"frame", nullptr}, {"note", "no measured frame at or after stages_frame"}};
  const Stages& s = stages_;
  const fs::path dir = out_dir / "stages";
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  WriteImage(dir / "original.png", s.current_bgr);
  WriteImage(dir / "previous.png", s.previous_bgr);
  // The difference is 0..255 grey levels by construction (positive part of 8-bit
  // differences); the core stores it as 8.8 fixed point (CV_16U, 256 D) or as float.
  cv::Mat diff8;
  s.difference.convertTo(diff8, CV_8U, s.difference.depth() == CV_16U ? 1.0 / 256.0 : 1.0);
  WriteImage(dir / "difference.png", diff8);
  // The profile, and its residual from the least-squares line over the whole width (the
  // paper's Fig. 2(d): the trend removed at the largest scale).
  const std::vector<double> detrended = Detrend(s.profile.lateral_m, s.profile.height_m);
  const std::vector<double> true_detrended = Detrend(s.profile.lateral_m, s.true_height_m);
  std::ofstream csv(dir / "profile.csv");
  csv << "row,col_px,confidence,lateral_m,height_m,detrended_m,true_height_m,true_detrended_m\n";
  for (std::size_t i = 0; i < s.profile.row.size(); ++i)
    csv << s.profile.row[i] << "," << CsvCell(s.profile.col_px[i]) << ","
        << CsvCell(s.profile.confidence[i]) << "," << CsvCell(s.profile.lateral_m[i]) << ","
        << CsvCell(s.profile.height_m[i]) << "," << CsvCell(detrended[i]) << ","
        << CsvCell(At(s.true_height_m, i)) << "," << CsvCell(At(true_detrended, i)) << "\n";
  if (!csv) throw std::runtime_error((dir / "profile.csv").string() + ": cannot write");
  return {{"frame", s.frame},
          {"signal", std::string(core::ChoiceName(scenario_.processing.stripe_signal))},
          {"extraction", std::string(core::ChoiceName(scenario_.processing.extraction))},
          {"window_px", {s.window.x, s.window.y, s.window.width, s.window.height}},
          {"motion_px", JsonNumber(s.motion_px)},
          {"files",
           {"stages/original.png", "stages/previous.png", "stages/difference.png",
            "stages/profile.csv"}}};
}

}  // namespace roughscan::app
