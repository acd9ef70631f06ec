// The `experiment:` section of a scenario: which of the paper's experiments a run scores
// and draws (docs/experiments.md), on top of the roughness every run reports.
//   survey        Fig. 3: per surface class met along the run (a terrain of strips), the
//                 run-averaged multiscale std, measured and true, on one log-log plot
//   edges         Fig. 4: locate this many roughness edges along the run at edge_scale_m
//                 (a documented change-point rule, core/change_point.hpp) and score them
//                 against the class map's edges (boundary.edge_error_m)
//   stages_frame  Fig. 2: keep the stripe-extraction stages of this frame (original,
//                 differenced red, extracted profile, detrended profile)
#pragma once

#include <cstdint>

#include "core/base/config_schema.hpp"

namespace roughscan::app {

struct ExperimentConfig {
  bool survey{false};
  int edges{0};                   // 0: no boundary scoring; 1 or 2 edges
  double edge_scale_m{0.100};     // the scale whose std locates the edges (Fig. 4: 100 mm)
  double edge_tolerance_m{0.05};  // an edge is found when |error| <= this
  std::int64_t stages_frame{-1};  // -1: no stages figure

  template <class V>
  void VisitFields(V& v) {
    v.Field("survey", survey,
            {.doc = "score and plot the multiscale std per surface class met (Fig. 3)"});
    v.Field("edges", edges,
            {.doc = "roughness edges to locate along the run and score (Fig. 4); 0: none",
             .min = 0,
             .max = 2});
    v.Field("edge_scale_m", edge_scale_m,
            {.doc = "scale whose per-frame variance locates the edges (one of processing.scales_m)",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 10});
    v.Field("edge_tolerance_m", edge_tolerance_m,
            {.doc = "an edge counts as found within this distance of the true one",
             .unit = "m",
             .min = 0,
             .max = 10});
    v.Field("stages_frame", stages_frame,
            {.doc = "frame whose stripe-extraction stages are kept for Fig. 2; -1: none",
             .unit = "frames",
             .min = -1,
             .max = 10000000});
  }
};

}  // namespace roughscan::app
