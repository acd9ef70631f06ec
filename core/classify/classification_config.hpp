// The `classification:` section of a scenario: nearest-template surface classification of
// the running-averaged multiscale signature (core/surface_classifier.hpp) against a
// template database (core/template_database.hpp, built by `roughscan templates build`).
#pragma once

#include <string>

#include "core/base/choice.hpp"
#include "core/base/config_schema.hpp"

namespace roughscan::core {

// classification.distance: the signature-to-template distance (core/surface_classifier.hpp).
enum class SignatureDistance { kGaussian, kZScored, kEuclidean };
inline constexpr ChoiceTable<SignatureDistance, 3> kSignatureDistanceNames{
    {{SignatureDistance::kGaussian, "gaussian"},
     {SignatureDistance::kZScored, "z"},
     {SignatureDistance::kEuclidean, "euclidean"}}};
constexpr const auto& ChoiceNames(SignatureDistance) { return kSignatureDistanceNames; }

struct ClassificationConfig {
  // Classify every frame; needs `templates`.
  bool enabled{false};
  // Template database (YAML, docs/templates.md); relative to the scenario file.
  std::string templates;
  // Distance between a signature and a template on y_k = ln(variance_k / 1 m^2):
  //   gaussian   sum_k z_k^2 + ln(s_k^2), z_k = (y_k - mu_k) / s_k: the negative log
  //              likelihood of a diagonal Gaussian per class (default; the ln s^2 term
  //              keeps a class with a wide spread from capturing every ambiguous frame)
  //   z          sum_k z_k^2 (z-scored Euclidean, per-class spread)
  //   euclidean  sum_k (y_k - mu_k)^2 (plain distance on log variance)
  SignatureDistance distance{SignatureDistance::kGaussian};
  // Add the colour cue (chromaticity and texture of the patch outside the stripe) to the
  // shape features; the database must hold colour statistics.
  bool colour{false};
  // Weight of the colour terms relative to the roughness terms in the distance.
  double colour_weight{1.0};
  // Floor added in quadrature to every template spread (ln units; 0.05 = 5 % in variance),
  // so a template built from near-identical signatures does not give infinite z-scores.
  double min_log_spread{0.05};

  template <class V>
  void VisitFields(V& v) {
    v.Field("enabled", enabled, {.doc = "classify each frame's running-averaged signature"});
    v.Field(
        "templates", templates,
        {.doc = "template database built by `roughscan templates build` (YAML)", .is_path = true});
    v.Field("distance", distance, {.doc = "signature-to-template distance on log variance"});
    v.Field("colour", colour,
            {.doc = "add the colour cue of the surface patch outside the stripe window"});
    v.Field("colour_weight", colour_weight,
            {.doc = "weight of the colour terms in the distance", .min = 0, .max = 100});
    v.Field("min_log_spread", min_log_spread,
            {.doc = "floor added in quadrature to each template spread (ln variance)",
             .min = 0,
             .max = 10});
  }

  // Cross-field rules; throws ConfigError naming the dotted key.
  void Validate() const {
    if (enabled && templates.empty())
      throw ConfigError("classification.templates",
                        "must name a template database when classification.enabled is true");
  }
};

}  // namespace roughscan::core
