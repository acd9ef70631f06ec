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
#include <map>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "app/backend.hpp"
#include "app/experiments.hpp"
#include "app/progress.hpp"
#include "app/scenario_loader.hpp"
#include "app/template_build.hpp"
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
  std::string roughness = "corrected-median";
  double roughness_floor_m2 = 1e-8;
  std::string colour_features = "log_rg,log_bg";
  std::string eval_seeds;  // transfer: replaces the plan's eval_seeds when given
  bool seeds_given = false;
  std::vector<std::string> sets;
  bool quiet = false;
  std::vector<std::string> argv;  // the command line, for the file's provenance
};

// "A-B" (inclusive range) or "A,B,C".
std::vector<std::uint64_t> ParseSeeds(const std::string& text,
                                      const std::string& option = "--seeds") {
  std::vector<std::uint64_t> seeds;
  const auto bad = [&] {
    return InputError(option + " " + text + ": must be 'A-B' or 'A,B,...' with decimal seeds");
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

// The scenario the database's processing header comes from: the base with the
// command line's overrides (and --frames).
Scenario HeaderScenario(const std::filesystem::path& base,
                        const std::vector<ScenarioOverride>& overrides) {
  return LoadScenario(base, overrides);
}

// "a,b,c" -> names, each a colour feature (core/colour_cue.hpp).
std::vector<std::string> ParseColourFeatures(const std::string& text) {
  std::vector<std::string> out;
  if (text == "none") return out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!core::ColourFeatureIndex(item)) {
      std::string known;
      for (auto n : core::kColourFeatureNames)
        known += (known.empty() ? "" : ", ") + std::string(n);
      throw InputError("--colour-features " + text + ": '" + item + "' is not a colour feature (" +
                       known + ", or none)");
    }
    out.push_back(item);
  }
  return out;
}

core::RoughnessSignature ParseRoughness(const std::string& text) {
  const auto parsed = core::ParseChoice<core::RoughnessSignature>(text);
  if (!parsed)
    throw InputError("--roughness " + text + ": " +
                     core::ChoiceError<core::RoughnessSignature>(text));
  return *parsed;
}

// The conditions and seeds of a build: a plan's, or the base scenario as one condition.
struct BuildInputs {
  std::filesystem::path base;
  std::vector<PlanCondition> conditions;
  std::vector<std::uint64_t> seeds;
  std::vector<ScenarioOverride> overrides;
};

BuildInputs ResolveBuild(const std::string& file, const std::vector<std::string>& sets,
                         const std::string& frames, const std::string& seeds_arg,
                         bool seeds_given) {
  BuildInputs in;
  for (const auto& s : sets) in.overrides.push_back(ParseSetArgument(s));
  std::string plan_frames;
  if (IsTemplatePlan(file)) {
    const TemplatePlan plan = LoadTemplatePlan(file);
    in.base = plan.base;
    in.conditions = plan.conditions;
    in.seeds = seeds_given || plan.seeds.empty() ? ParseSeeds(seeds_arg) : plan.seeds;
    plan_frames = plan.frames;
  } else {
    in.base = file;
    PlanCondition c;
    c.name = "base";
    c.set = sets;  // the record says what the one condition was
    in.conditions.push_back(c);
    in.overrides.clear();
    in.seeds = ParseSeeds(seeds_arg);
  }
  const std::string f = frames.empty() ? plan_frames : frames;
  if (!f.empty()) in.overrides.push_back({"frames", f, "--frames " + f});
  return in;
}

int BuildTemplates(const TemplatesArgs& args) {
  const std::vector<core::SurfaceClass> classes = ParseClasses(args.classes);
  const BuildInputs in =
      ResolveBuild(args.base, args.sets, args.frames, args.seeds, args.seeds_given);
  SignatureForm form;
  form.roughness = ParseRoughness(args.roughness);
  form.roughness_floor_m2 = args.roughness_floor_m2;
  form.colour_features = ParseColourFeatures(args.colour_features);

  std::vector<ScenarioOverride> header_overrides = in.overrides;
  for (const auto& kv : in.conditions[0].set) header_overrides.push_back(ParseSetArgument(kv));
  const Scenario base = HeaderScenario(in.base, header_overrides);
  std::size_t runs = 0;
  for (const auto& c : in.conditions) runs += classes.size() * c.SeedsOr(in.seeds).size();
  Progress progress("templates", base.frames * static_cast<std::int64_t>(runs), "frames",
                    !args.quiet);
  FrameProgress frame_progress(progress);
  std::vector<Signature> signatures;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t c = 0; c < in.conditions.size(); ++c)
    CollectSignatures(in.base, in.overrides, in.conditions[c], c, classes, in.seeds, frame_progress,
                      signatures);
  progress.Finish();

  core::TemplateDatabase db =
      MakeDatabase(DatabaseHeader(base, form), signatures, [](const Signature&) { return true; });
  if (db.templates.empty())
    throw std::runtime_error("no template run produced a signature (frames " +
                             std::to_string(base.frames) + " <= running_average_frames " +
                             std::to_string(db.running_average_frames) + "?)");
  for (const auto& a : args.argv) db.built_with += (db.built_with.empty() ? "" : " ") + a;
  // Every seed any condition ran (`roughscan run` refuses to classify on them).
  for (const auto& c : in.conditions) {
    for (auto seed : c.SeedsOr(in.seeds))
      if (std::find(db.seeds.begin(), db.seeds.end(), seed) == db.seeds.end())
        db.seeds.push_back(seed);
    db.conditions.push_back(c.Record());
    db.conditions.back().runs =
        static_cast<std::int64_t>(classes.size() * c.SeedsOr(in.seeds).size());
  }
  // Held out: one condition at a time when there are several (the confidence then holds
  // for conditions the templates did not see), else one seed at a time.
  const bool by_condition = in.conditions.size() > 1;
  db.confidence_temperatures = FitCalibration(
      db, signatures,
      [&](const Signature& s) { return by_condition ? s.condition_index : s.seed_index; },
      by_condition ? in.conditions.size() : in.conditions[0].SeedsOr(in.seeds).size(),
      by_condition ? "condition" : "seed", base.classification);
  core::SaveTemplateDatabase(db, args.out);

  if (!args.quiet) {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "roughscan templates build: %zu classes, %zu seeds, %zu conditions in %.1f s -> %s\n",
        classes.size(), db.seeds.size(), in.conditions.size(), s, args.out.c_str());
    std::printf("  %-14s %10s   std per scale (mm, %s)\n", "class", "signatures",
                std::string(core::ChoiceName(db.roughness_signature)).c_str());
    for (const auto& t : db.templates) {
      std::printf("  %-14s %10lld  ", std::string(core::SurfaceClassName(t.surface)).c_str(),
                  static_cast<long long>(t.signatures));
      for (double m : t.ln_variance_mean) std::printf(" %7.3f", std::exp(0.5 * m) * 1e3);
      std::printf("\n");
    }
    // (A build fits no logistic model any more: the confidence is the posterior at T.)
    for (const auto& t : db.confidence_temperatures)
      std::printf(
          "  confidence temperature %-9s %-9s T = %.4g (held-out %s accuracy %.4f, %lld), "
          "unknown above q = %.4g\n",
          std::string(core::ChoiceName(t.distance)).c_str(), t.colour ? "+ colour" : "",
          t.temperature, t.held_out.c_str(), t.held_out_accuracy,
          static_cast<long long>(t.signatures), t.unknown_mean_z2);
  }
  return 0;
}

// The signature forms `templates transfer` compares (docs/templates.md, "Signatures"):
// the shipped raw variance with chromaticity and texture, then the corrected variance
// with each colour form.
std::vector<std::pair<std::string, SignatureForm>> TransferForms(double floor_m2) {
  const auto form = [&](core::RoughnessSignature r, std::vector<std::string> colour) {
    SignatureForm f;
    f.roughness = r;
    f.roughness_floor_m2 = floor_m2;
    f.colour_features = std::move(colour);
    return f;
  };
  using R = core::RoughnessSignature;
  return {
      {"raw+chroma+texture", form(R::kRaw, {"chroma_r", "chroma_g", "ln_texture"})},
      {"corrected+chroma+texture", form(R::kCorrected, {"chroma_r", "chroma_g", "ln_texture"})},
      {"corrected+chroma", form(R::kCorrected, {"chroma_r", "chroma_g"})},
      {"corrected+logchroma", form(R::kCorrected, {"log_rg", "log_bg"})},
      {"corrected+logchroma+texture", form(R::kCorrected, {"log_rg", "log_bg", "ln_texture"})},
      {"median+logchroma", form(R::kCorrectedMedian, {"log_rg", "log_bg"})},
      {"median+chroma", form(R::kCorrectedMedian, {"chroma_r", "chroma_g"})},
  };
}

// Per condition and class, mean and std of every feature (ln raw and corrected variance
// per scale, every colour feature): which component moves with the light.
void WriteFeatureTable(const std::filesystem::path& file, const core::TemplateDatabase& header,
                       const std::vector<PlanCondition>& conditions,
                       const std::vector<Signature>& signatures) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f) throw std::runtime_error(file.string() + ": cannot write");
  std::fprintf(f, "condition,class,feature,mean,std,n\n");
  for (std::size_t c = 0; c < conditions.size(); ++c)
    for (core::SurfaceClass surface : core::kMeasurableClasses) {
      std::vector<std::string> names;
      std::vector<std::vector<double>> values;
      for (const Signature& s : signatures) {
        if (s.condition_index != c || s.surface != surface) continue;
        std::vector<double> v;
        std::vector<double> corrected(s.variance_m2.size());
        core::SignatureVariances(core::RoughnessSignature::kCorrected, header.roughness_floor_m2,
                                 s.variance_m2, s.floor_m2, corrected);
        for (std::size_t k = 0; k < s.variance_m2.size(); ++k) {
          v.push_back(core::LogVariance(s.variance_m2[k]));
          v.push_back(core::LogVariance(corrected[k]));
        }
        for (double x : s.colour) v.push_back(x);
        values.push_back(std::move(v));
      }
      if (values.empty()) continue;
      for (std::size_t k = 0; k < header.scales_m.size(); ++k) {
        const std::string mm =
            std::to_string(static_cast<int>(std::lround(header.scales_m[k] * 1e3)));
        names.push_back("ln_raw_" + mm + "mm");
        names.push_back("ln_corrected_" + mm + "mm");
      }
      for (auto n : core::kColourFeatureNames) names.emplace_back(n);
      for (std::size_t j = 0; j < names.size(); ++j) {
        double sum = 0, sum2 = 0;
        int n = 0;
        for (const auto& v : values)
          if (std::isfinite(v[j])) sum += v[j], sum2 += v[j] * v[j], ++n;
        const double mean = n ? sum / n : NAN;
        const double sd = n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : NAN;
        std::fprintf(f, "%s,%s,%s,%.9g,%.9g,%d\n", conditions[c].name.c_str(),
                     std::string(core::SurfaceClassName(surface)).c_str(), names[j].c_str(), mean,
                     sd, n);
      }
    }
  std::fclose(f);
}

// Every signature of a transfer run, one row each (role: `build` for the single-condition
// template seeds, `eval` for the eval seeds, `mixed` for the mixed build's runs): the
// raw material of transfer.csv, so that a classifier rule can be studied without
// re-rendering. Per scale the running-averaged window variance, noise floor and median of
// v - F; then every colour feature (core/colour_cue.hpp order).
void WriteSignatureTable(const std::filesystem::path& file, const core::TemplateDatabase& header,
                         const std::vector<PlanCondition>& conditions,
                         const std::vector<PlanCondition>& mixed,
                         const std::vector<Signature>& signatures) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f) throw std::runtime_error(file.string() + ": cannot write");
  std::fprintf(f, "role,condition,seed,class");
  for (const char* what : {"variance_m2", "floor_m2", "median_corrected_m2"})
    for (double scale : header.scales_m)
      std::fprintf(f, ",%s_%dmm", what, static_cast<int>(std::lround(scale * 1e3)));
  for (auto n : core::kColourFeatureNames) std::fprintf(f, ",%s", std::string(n).c_str());
  std::fprintf(f, "\n");
  const std::size_t n = conditions.size();
  for (const Signature& s : signatures) {
    const std::size_t c = s.condition_index;
    const char* role = c < n ? "build" : c < 2 * n ? "eval" : "mixed";
    const std::string& name = c < 2 * n ? conditions[c % n].name : mixed[c - 2 * n].name;
    std::fprintf(f, "%s,%s,%llu,%s", role, name.c_str(), static_cast<unsigned long long>(s.seed),
                 std::string(core::SurfaceClassName(s.surface)).c_str());
    for (const auto* v : {&s.variance_m2, &s.floor_m2, &s.median_corrected_m2})
      for (std::size_t k = 0; k < header.scales_m.size(); ++k)
        std::fprintf(f, ",%.9g", k < v->size() ? (*v)[k] : NAN);
    for (double x : s.colour) std::fprintf(f, ",%.9g", x);
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

// The mixed templates' classifications of a transfer, one row each: `held_out` (the
// calibration's leave-one-condition-out classifications of the mixed build's signatures,
// condition = the held-out one) and `eval` (the eval seeds in the plan's conditions), per
// signature form, distance and cue: the raw material of a confidence rule.
void WriteClassifications(
    const std::filesystem::path& file, const std::vector<PlanCondition>& conditions,
    const std::vector<PlanCondition>& mixed,
    const std::map<std::string,
                   std::pair<std::vector<ClassifiedSignature>, std::vector<ClassifiedSignature>>>&
        classified) {
  std::FILE* f = std::fopen(file.string().c_str(), "w");
  if (!f) throw std::runtime_error(file.string() + ": cannot write");
  std::fprintf(f,
               "form,role,distance,cue,condition,class,nearest,unknown,margin,mean_z2,"
               "posterior,confidence\n");
  const std::size_t n = conditions.size();
  for (const auto& [form, both] : classified)
    for (const bool eval : {false, true})
      for (const ClassifiedSignature& r : eval ? both.second : both.first) {
        const std::size_t c = r.condition_index;
        const std::string& name = c < 2 * n ? conditions[c % n].name : mixed[c - 2 * n].name;
        std::fprintf(f, "%s,%s,%s,%s,%s,%s,%s,%d,%.9g,%.9g,%.9g,%.9g\n", form.c_str(),
                     eval ? "eval" : "held_out", std::string(core::ChoiceName(r.distance)).c_str(),
                     r.colour ? "roughness+colour" : "roughness", name.c_str(),
                     std::string(core::SurfaceClassName(r.surface)).c_str(),
                     std::string(core::SurfaceClassName(r.nearest)).c_str(), r.unknown ? 1 : 0,
                     r.margin, r.mean_z2, r.posterior, r.confidence);
      }
  std::fclose(f);
}

// `templates transfer PLAN --out DIR`: per condition A of the plan, templates from the
// build seeds in A; the mixed-condition templates from the plan's `mixed` build plan;
// each classifies the eval seeds' signatures of every condition B, with and without
// colour, for every signature form. Writes DIR/transfer.csv, DIR/features.csv and
// DIR/signatures.csv.
int TransferTemplates(const TemplatesArgs& args) {
  TemplatePlan plan = LoadTemplatePlan(args.base);
  if (!args.eval_seeds.empty()) plan.eval_seeds = ParseSeeds(args.eval_seeds, "--eval-seeds");
  if (plan.eval_seeds.empty() || plan.seeds.empty() || plan.mixed.empty())
    throw InputError(args.base + ": a transfer plan needs 'seeds', 'eval_seeds' and 'mixed'");
  const TemplatePlan mixed = LoadTemplatePlan(plan.mixed);
  const std::vector<core::SurfaceClass> classes = ParseClasses(args.classes);
  std::vector<ScenarioOverride> overrides;
  for (const auto& s : args.sets) overrides.push_back(ParseSetArgument(s));
  const std::string frames = args.frames.empty() ? plan.frames : args.frames;
  if (!frames.empty()) overrides.push_back({"frames", frames, "--frames " + frames});
  const std::vector<std::uint64_t> mixed_seeds = mixed.seeds.empty() ? plan.seeds : mixed.seeds;
  // The eval seeds must be no build seed: not the plan's, nor any mixed condition's.
  std::vector<std::uint64_t> build_seeds = plan.seeds;
  for (const auto& c : plan.conditions) {
    if (!c.seeds.empty())
      throw InputError(args.base + ": key 'conditions' (" + c.name +
                       "): a transfer plan's conditions take the plan's seeds, not their own");
  }
  std::size_t mixed_runs = 0;
  for (const auto& c : mixed.conditions) {
    const auto& seeds = c.SeedsOr(mixed_seeds);
    build_seeds.insert(build_seeds.end(), seeds.begin(), seeds.end());
    mixed_runs += seeds.size();
  }
  for (auto seed : plan.eval_seeds)
    if (std::find(build_seeds.begin(), build_seeds.end(), seed) != build_seeds.end())
      throw InputError((args.eval_seeds.empty() ? args.base + ": key 'eval_seeds'"
                                                : "--eval-seeds " + args.eval_seeds) +
                       " holds " + std::to_string(seed) + ", a build seed");
  const Scenario base = HeaderScenario(plan.base, overrides);
  const std::size_t n = plan.conditions.size(), m = mixed.conditions.size();
  Progress progress(
      "transfer",
      base.frames * static_cast<std::int64_t>(classes.size()) *
          static_cast<std::int64_t>(n * (plan.seeds.size() + plan.eval_seeds.size()) + mixed_runs),
      "frames", !args.quiet);
  FrameProgress frame_progress(progress);
  // Condition indices: 0..n-1 build seeds of the plan's conditions, n..2n-1 their eval
  // seeds, 2n.. the mixed build's conditions.
  std::vector<Signature> signatures;
  for (std::size_t c = 0; c < n; ++c) {
    CollectSignatures(plan.base, overrides, plan.conditions[c], c, classes, plan.seeds,
                      frame_progress, signatures);
    CollectSignatures(plan.base, overrides, plan.conditions[c], n + c, classes, plan.eval_seeds,
                      frame_progress, signatures);
  }
  for (std::size_t c = 0; c < m; ++c)
    CollectSignatures(mixed.base, overrides, mixed.conditions[c], 2 * n + c, classes, mixed_seeds,
                      frame_progress, signatures);
  progress.Finish();

  std::filesystem::create_directories(args.out);
  const std::filesystem::path csv = std::filesystem::path(args.out) / "transfer.csv";
  std::FILE* f = std::fopen(csv.string().c_str(), "w");
  if (!f) throw std::runtime_error(csv.string() + ": cannot write");
  std::fprintf(f,
               "form,templates,condition,cue,signatures,accuracy,unknown,wrong,"
               "mean_confidence_wrong,calibrated,confusions,mean_confidence_right\n");
  // Per form, the mixed templates' classifications: held out (calibration) and eval.
  std::map<std::string,
           std::pair<std::vector<ClassifiedSignature>, std::vector<ClassifiedSignature>>>
      classified;
  for (const auto& [label, form] : TransferForms(args.roughness_floor_m2)) {
    const core::TemplateDatabase header = DatabaseHeader(base, form);
    // The databases: one per condition A (build seeds), and the mixed one with its
    // leave-one-condition-out calibration.
    std::vector<std::pair<std::string, core::TemplateDatabase>> dbs;
    for (std::size_t a = 0; a < n; ++a) {
      dbs.emplace_back(plan.conditions[a].name,
                       MakeDatabase(header, signatures,
                                    [a](const Signature& s) { return s.condition_index == a; }));
      dbs.back().second.conditions = {plan.conditions[a].Record()};
    }
    core::TemplateDatabase mixed_db = MakeDatabase(
        header, signatures, [n](const Signature& s) { return s.condition_index >= 2 * n; });
    for (const auto& c : mixed.conditions) mixed_db.conditions.push_back(c.Record());
    mixed_db.confidence_temperatures = FitCalibration(
        mixed_db, signatures,
        [n](const Signature& s) {
          return s.condition_index >= 2 * n ? s.condition_index - 2 * n : std::size_t(-1);
        },
        m, "condition", base.classification, &classified[label].first);
    dbs.emplace_back("mixed", std::move(mixed_db));
    for (const auto& [name, db] : dbs)
      for (const bool colour : {true, false}) {
        core::ClassifierOptions options = core::ClassifierOptions::FromConfig(base.classification);
        options.use_colour = colour && db.has_colour();
        if (colour && !db.has_colour()) continue;
        const core::SurfaceClassifier probe(db, options);
        for (std::size_t b = 0; b < n; ++b) {
          const Evaluation e = Evaluate(
              db, options, signatures,
              [n, b](const Signature& s) { return s.condition_index == n + b; },
              name == "mixed" ? &classified[label].second : nullptr);
          // Confusions as "true>said:n" joined by ';' (one CSV cell).
          std::string confusions;
          for (const auto& [pair, count] : e.confusions)
            confusions += (confusions.empty() ? "" : ";") +
                          std::string(core::SurfaceClassName(pair.first)) + ">" +
                          std::string(core::SurfaceClassName(pair.second)) + ":" +
                          std::to_string(count);
          std::fprintf(
              f, "%s,%s,%s,%s,%lld,%.6f,%lld,%lld,%.6f,%d,%s,%.6f\n", label.c_str(), name.c_str(),
              plan.conditions[b].name.c_str(), colour ? "roughness+colour" : "roughness",
              static_cast<long long>(e.signatures), e.accuracy(), static_cast<long long>(e.unknown),
              static_cast<long long>(e.wrong), e.mean_confidence_wrong(),
              probe.calibrated() ? 1 : 0, confusions.c_str(), e.mean_confidence_right());
        }
      }
  }
  std::fclose(f);
  WriteClassifications(std::filesystem::path(args.out) / "classifications.csv", plan.conditions,
                       mixed.conditions, classified);
  std::vector<PlanCondition> all = plan.conditions;
  for (std::size_t c = 0; c < n; ++c) {
    all.push_back(plan.conditions[c]);
    all.back().name += "_eval";
  }
  for (const auto& c : mixed.conditions) {
    all.push_back(c);
    all.back().name = "mixed_" + c.name;
  }
  WriteFeatureTable(std::filesystem::path(args.out) / "features.csv",
                    DatabaseHeader(base, SignatureForm{}), all, signatures);
  WriteSignatureTable(std::filesystem::path(args.out) / "signatures.csv",
                      DatabaseHeader(base, SignatureForm{}), plan.conditions, mixed.conditions,
                      signatures);
  if (!args.quiet) std::printf("roughscan templates transfer: %s\n", csv.string().c_str());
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
  build
      ->add_option("base", args->base,
                   "base scenario (YAML; its terrain is replaced per class), or a build plan "
                   "with `conditions` (docs/templates.md)")
      ->required();
  build->add_option("--out", args->out, "database file to write (YAML)")->required();
  CLI::Option* seeds =
      build->add_option("--seeds", args->seeds,
                        "template seeds: 'A-B' or 'A,B,...' (default 900001-900004, or the "
                        "plan's; keep them apart from every evaluation seed)");
  build->add_option("--frames", args->frames, "frames per template run (overrides `frames`)");
  build->add_option("--classes", args->classes, "classes to build (default: all seven)");
  build->add_option("--roughness", args->roughness,
                    "roughness signature: corrected-median (median of v - noise floor, default), "
                    "corrected (V - F) or raw (V)");
  build->add_option("--colour-features", args->colour_features,
                    "colour features, comma-separated (default log_rg,log_bg; none: no colour)");
  build->add_option("--set", args->sets, "KEY=VALUE: set a base scenario key")
      ->expected(1)
      ->take_all();
  build->add_flag("--quiet", args->quiet, "no progress display and no summary");
  build->callback([args, seeds, &action] {
    // The provenance line holds what made the numbers, not where they were written (a
    // database built twice into two places is the same file, byte for byte).
    args->seeds_given = seeds->count() > 0;
    args->argv = {"roughscan", "templates", "build", args->base};
    if (args->seeds_given) args->argv.insert(args->argv.end(), {"--seeds", args->seeds});
    if (!args->frames.empty()) args->argv.insert(args->argv.end(), {"--frames", args->frames});
    if (!args->classes.empty()) args->argv.insert(args->argv.end(), {"--classes", args->classes});
    args->argv.insert(args->argv.end(),
                      {"--roughness", args->roughness, "--colour-features", args->colour_features});
    for (const auto& s : args->sets) args->argv.insert(args->argv.end(), {"--set", s});
    action = [args] { return BuildTemplates(*args); };
  });

  CLI::App* transfer = templates->add_subcommand(
      "transfer",
      "Build in each condition, classify in every condition (the transfer matrix); CSV out");
  transfer->add_option("plan", args->base, "transfer plan (YAML, docs/templates.md)")->required();
  transfer
      ->add_option("--out", args->out, "folder for transfer.csv, features.csv and signatures.csv")
      ->required();
  transfer->add_option("--frames", args->frames, "frames per run (overrides the plan's)");
  transfer->add_option("--classes", args->classes, "classes (default: all seven)");
  transfer->add_option("--eval-seeds", args->eval_seeds,
                       "eval seeds, 'A-B' or 'A,B,...' (replace the plan's eval_seeds)");
  transfer->add_option("--set", args->sets, "KEY=VALUE: set a base scenario key")
      ->expected(1)
      ->take_all();
  transfer->add_flag("--quiet", args->quiet, "no progress display");
  transfer->callback([args, &action] { action = [args] { return TransferTemplates(*args); }; });
}

}  // namespace roughscan::app
