// `roughscan templates build BASE.yaml --out FILE [--seeds A-B|A,B,...] [--frames N]
//  [--classes a,b,...] [--set KEY=VALUE]... [--quiet]`
//
// Builds the surface template database (core/template_database.hpp, docs/templates.md):
// for every class and every seed, the base scenario is run on a terrain of that class
// alone (terrain.base.type = class, no regions, seed = the template seed); every frame
// whose running average holds K measured frames gives one signature (the averaged
// multiscale variance and the averaged colour cue). Per class the file keeps the mean and
// spread of ln variance per scale and of the colour features.
//
// Seeds: template seeds are 900001 and up (the default is 900001-900004); every shipped
// evaluation scenario uses seeds below 900000, and `roughscan run` refuses to classify on
// a seed the database lists.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "app/backend.hpp"
#include "app/experiments.hpp"
#include "app/progress.hpp"
#include "app/scenario_loader.hpp"
#include "app/verbs.hpp"
#include "core/classify/colour_cue.hpp"
#include "core/classify/surface_classifier.hpp"
#include "core/classify/template_database.hpp"
#include "core/measure/frame_loop.hpp"
#include "core/measure/pipeline.hpp"

namespace roughscan::app {

namespace {

struct TemplatesArgs {
  std::string base;
  std::string out;
  std::string seeds = "900001-900004";
  std::string frames;
  std::string classes;
  std::vector<std::string> sets;
  bool quiet = false;
  std::vector<std::string> argv;  // the command line, for the file's provenance
};

// "A-B" (inclusive range) or "A,B,C".
std::vector<std::uint64_t> ParseSeeds(const std::string& text) {
  std::vector<std::uint64_t> seeds;
  const auto bad = [&] {
    return InputError("--seeds " + text + ": must be 'A-B' or 'A,B,...' with decimal seeds");
  };
  try {
    const auto dash = text.find('-');
    if (dash != std::string::npos) {
      std::size_t u1 = 0, u2 = 0;
      const std::string a = text.substr(0, dash), b = text.substr(dash + 1);
      const std::uint64_t lo = std::stoull(a, &u1), hi = std::stoull(b, &u2);
      if (u1 != a.size() || u2 != b.size() || hi < lo || hi - lo > 10000) throw bad();
      for (std::uint64_t s = lo; s <= hi; ++s) seeds.push_back(s);
      return seeds;
    }
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      std::size_t used = 0;
      seeds.push_back(std::stoull(item, &used));
      if (used != item.size()) throw bad();
    }
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (seeds.empty()) throw bad();
  return seeds;
}

std::vector<core::SurfaceClass> ParseClasses(const std::string& text) {
  if (text.empty()) return {core::kMeasurableClasses.begin(), core::kMeasurableClasses.end()};
  std::vector<core::SurfaceClass> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto c = core::ParseSurfaceClass(item);
    if (!c || *c == core::SurfaceClass::kUnknown)
      throw InputError("--classes " + text + ": '" + item +
                       "' is not a surface class (smooth, dirt, grass, mulch, gravel, "
                       "coarse_gravel, rough_paper)");
    out.push_back(*c);
  }
  return out;
}

// One signature of a template run, kept for the confidence temperature's fit.
struct Signature {
  core::SurfaceClass surface;
  std::size_t seed_index;
  std::vector<double> variance_m2, colour;
};

// The signatures of one template run, as a frame observer: every measured frame whose
// running average holds K measured frames of `surface` gives one (the averaged multiscale
// variance and the averaged colour cue of the same frames).
class SignatureCollector : public core::FrameObserver {
 public:
  SignatureCollector(const Scenario& scenario, const Backend& backend,
                     const core::RoughnessPipeline& pipeline, core::SurfaceClass surface,
                     std::size_t seed_index, core::TemplateAccumulator& accumulator,
                     std::vector<Signature>& kept)
      : k_(scenario.processing.running_average_frames),
        simulator_(backend.simulator),
        pipeline_(pipeline),
        surface_(surface),
        seed_index_(seed_index),
        accumulator_(accumulator),
        kept_(kept),
        colour_average_(k_),
        colour_(core::kColourFeatureCount) {}

  void OnFrame(const core::Frame& frame, const core::FrameResult* result,
               const core::FrameTiming&) override {
    if (!result || !result->has_measurement) return;
    core::ColourFeatures cue;
    if (MeasureFrameColour(frame.bgr, pipeline_.stripe_windows(), cue)) colour_average_.Add(cue);
    // A signature once the running average holds K measured frames of this surface.
    if (++measured_ < k_) return;
    if (simulator_ && simulator_->truth().class_under_stripe != surface_) return;
    core::ColourFeatures mean;
    colour_average_.Mean(mean);
    colour_.assign(mean.begin(), mean.end());
    accumulator_.Add(surface_, result->average_variance_m2, colour_);
    kept_.push_back({surface_, seed_index_, result->average_variance_m2, colour_});
  }

 private:
  int k_;
  const sim::Simulator* simulator_;
  const core::RoughnessPipeline& pipeline_;
  core::SurfaceClass surface_;
  std::size_t seed_index_;
  core::TemplateAccumulator& accumulator_;
  std::vector<Signature>& kept_;
  ColourAverage colour_average_;
  std::vector<double> colour_;
  std::int64_t measured_ = 0;
};

// One template run: `scenario` on a terrain of `surface` alone, through the frame loop,
// with the pipeline measuring in the head's geometry (PipelineCalibration, as `run`
// does); adds its signatures to the accumulator and to `kept` (tagged with `seed_index`).
void RunTemplate(const Scenario& scenario, core::SurfaceClass surface, std::size_t seed_index,
                 core::TemplateAccumulator& accumulator, std::vector<Signature>& kept,
                 FrameProgress& progress) {
  const core::Calibration scenario_calibration = CalibrationFor(scenario);
  Backend backend = MakeBackend(scenario, scenario_calibration);
  const core::Calibration calibration =
      PipelineCalibration(scenario, backend, scenario_calibration);
  if (backend.platform) backend.platform->SetVelocity(scenario.platform.speed_m_s, 0.0);
  core::RoughnessPipeline pipeline(calibration, scenario.processing);
  SignatureCollector signatures(scenario, backend, pipeline, surface, seed_index, accumulator,
                                kept);
  core::FrameLoop loop(*backend.head, &pipeline, scenario.frames);
  loop.AddObserver(signatures);
  loop.AddObserver(progress);
  loop.Run();
  accumulator.CountRun(surface);
}

// Confidence temperatures, leave one seed out: for every held-out seed the templates of
// the other seeds classify its signatures; per classifier setting (each distance, with
// and without colour; the scenario's colour_weight and min_log_spread) the temperature
// is fitted on all held-out distances together (core::FitConfidenceTemperature).
std::vector<core::ConfidenceTemperature> FitTemperatures(const core::TemplateDatabase& db,
                                                         const std::vector<Signature>& kept,
                                                         std::size_t seeds,
                                                         const core::ClassificationConfig& cls) {
  std::vector<core::ConfidenceTemperature> out;
  if (seeds < 2) return out;  // nothing is held out with one seed
  for (const auto distance : {core::SignatureDistance::kGaussian, core::SignatureDistance::kZScored,
                              core::SignatureDistance::kEuclidean})
    for (const bool colour : {false, true}) {
      if (colour && !db.has_colour()) continue;
      core::ClassifierOptions options;
      options.distance = distance;
      options.use_colour = colour;
      options.colour_weight = cls.colour_weight;
      options.min_log_spread = cls.min_log_spread;
      std::vector<std::vector<double>> distances;
      std::vector<int> truth;
      for (std::size_t held = 0; held < seeds; ++held) {
        core::TemplateAccumulator fold(db.scales_m, db.colour_features.size());
        for (const Signature& sig : kept)
          if (sig.seed_index != held) fold.Add(sig.surface, sig.variance_m2, sig.colour);
        core::TemplateDatabase fold_db = db;
        fold_db.confidence_temperatures.clear();
        fold_db.templates = fold.Finish();
        if (fold_db.templates.empty()) continue;
        core::SurfaceClassifier classifier(fold_db, options);
        for (const Signature& sig : kept) {
          if (sig.seed_index != held) continue;
          int t = -1;
          for (std::size_t c = 0; c < fold_db.templates.size(); ++c)
            if (fold_db.templates[c].surface == sig.surface) t = static_cast<int>(c);
          if (t < 0) continue;
          classifier.Classify(sig.variance_m2, colour ? std::span<const double>(sig.colour)
                                                      : std::span<const double>());
          const auto d = classifier.distances();
          distances.emplace_back(d.begin(), d.end());
          truth.push_back(t);
        }
      }
      if (distances.empty()) continue;
      core::ConfidenceTemperature t;
      t.distance = distance;
      t.colour = colour;
      t.colour_weight = options.colour_weight;
      t.min_log_spread = options.min_log_spread;
      t.temperature = core::FitConfidenceTemperature(distances, truth);
      t.signatures = static_cast<std::int64_t>(distances.size());
      double right = 0;
      for (std::size_t i = 0; i < distances.size(); ++i) {
        const auto& d = distances[i];
        right += std::min_element(d.begin(), d.end()) - d.begin() == truth[i];
      }
      t.held_out_accuracy = right / static_cast<double>(distances.size());
      out.push_back(t);
    }
  return out;
}

int BuildTemplates(const TemplatesArgs& args) {
  const std::vector<std::uint64_t> seeds = ParseSeeds(args.seeds);
  const std::vector<core::SurfaceClass> classes = ParseClasses(args.classes);
  std::vector<ScenarioOverride> overrides;
  for (const auto& s : args.sets) overrides.push_back(ParseSetArgument(s));
  if (!args.frames.empty()) overrides.push_back({"frames", args.frames, "--frames " + args.frames});
  const Scenario base = LoadScenario(args.base, overrides);
  if (base.backend != "sim")
    throw InputError(base.source.Where("backend") +
                     ": templates are built on the simulator (backend: sim), got '" + base.backend +
                     "'");

  core::TemplateAccumulator accumulator(base.processing.scales_m, core::kColourFeatureCount);
  Progress progress("templates",
                    base.frames * static_cast<std::int64_t>(seeds.size() * classes.size()),
                    "frames", !args.quiet);
  FrameProgress frame_progress(progress);
  std::vector<Signature> kept;
  const auto start = std::chrono::steady_clock::now();
  for (core::SurfaceClass surface : classes)
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      Scenario s = base;
      s.seed = seeds[i];
      s.terrain.base.type = sim::TerrainSurfaceOf(surface);
      s.terrain.regions.clear();
      s.classification.enabled = false;
      RunTemplate(s, surface, i, accumulator, kept, frame_progress);
    }
  progress.Finish();

  core::TemplateDatabase db;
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
  for (auto name : core::kColourFeatureNames) db.colour_features.emplace_back(name);
  for (const auto& a : args.argv) db.built_with += (db.built_with.empty() ? "" : " ") + a;
  db.seeds = seeds;
  db.templates = accumulator.Finish();
  if (db.templates.empty())
    throw std::runtime_error("no template run produced a signature (frames " +
                             std::to_string(base.frames) + " <= running_average_frames " +
                             std::to_string(db.running_average_frames) + "?)");
  db.confidence_temperatures = FitTemperatures(db, kept, seeds.size(), base.classification);
  core::SaveTemplateDatabase(db, args.out);

  if (!args.quiet) {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("roughscan templates build: %zu classes x %zu seeds in %.1f s -> %s\n",
                classes.size(), seeds.size(), s, args.out.c_str());
    std::printf("  %-14s %10s   std per scale (mm)\n", "class", "signatures");
    for (const auto& t : db.templates) {
      std::printf("  %-14s %10lld  ", std::string(core::SurfaceClassName(t.surface)).c_str(),
                  static_cast<long long>(t.signatures));
      for (double m : t.ln_variance_mean) std::printf(" %7.3f", std::exp(0.5 * m) * 1e3);
      std::printf("\n");
    }
    for (const auto& t : db.confidence_temperatures)
      std::printf("  confidence temperature %-9s %-9s T = %.4g (held-out accuracy %.4f, %lld)\n",
                  std::string(core::ChoiceName(t.distance)).c_str(), t.colour ? "+ colour" : "",
                  t.temperature, t.held_out_accuracy, static_cast<long long>(t.signatures));
  }
  return 0;
}

}  // namespace

void AddTemplatesVerb(CLI::App& root, VerbAction& action) {
  auto args = std::make_shared<TemplatesArgs>();
  CLI::App* templates =
      root.add_subcommand("templates", "Surface template database for classification");
  templates->require_subcommand(1);
  CLI::App* build = templates->add_subcommand(
      "build", "Run simulator scenarios per surface class on template seeds; write the database");
  build->add_option("base", args->base, "base scenario (YAML); its terrain is replaced per class")
      ->required();
  build->add_option("--out", args->out, "database file to write (YAML)")->required();
  build->add_option("--seeds", args->seeds,
                    "template seeds: 'A-B' or 'A,B,...' (default 900001-900004; keep them apart "
                    "from every evaluation seed)");
  build->add_option("--frames", args->frames, "frames per template run (overrides `frames`)");
  build->add_option("--classes", args->classes, "classes to build (default: all seven)");
  build->add_option("--set", args->sets, "KEY=VALUE: set a base scenario key")
      ->expected(1)
      ->take_all();
  build->add_flag("--quiet", args->quiet, "no progress display and no summary");
  build->callback([args, &action] {
    // The provenance line holds what made the numbers, not where they were written (a
    // database built twice into two places is the same file, byte for byte).
    args->argv = {"roughscan", "templates", "build", args->base, "--seeds", args->seeds};
    if (!args->frames.empty()) args->argv.insert(args->argv.end(), {"--frames", args->frames});
    if (!args->classes.empty()) args->argv.insert(args->argv.end(), {"--classes", args->classes});
    for (const auto& s : args->sets) args->argv.insert(args->argv.end(), {"--set", s});
    action = [args] { return BuildTemplates(*args); };
  });
}

}  // namespace roughscan::app
