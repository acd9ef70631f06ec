// The `navigation:` section of a scenario (paper §4): survey, smoothing, segmentation,
// labelling, the traversability map and the navigator. Defaults follow the paper where it
// gives a number (15-degree tilt steps, a patch about 1.5 m ahead, drive about 1.5 m);
// the rest is documented in docs/navigation.md.
#pragma once

#include <string>
#include <vector>

#include "core/base/choice.hpp"
#include "core/base/config_schema.hpp"
#include "core/base/math.hpp"
#include "core/survey/csc_segmenter.hpp"
#include "core/survey/snn_filter.hpp"
#include "core/survey/survey.hpp"

namespace roughscan::core {

// The segmenter whose regions drive the robot: the Colour Structure Code (core) or the
// OpenCV graph-segmentation baseline (app/ only: it needs opencv_ximgproc, a contrib module
// the core does not link; the app hands it to the behaviour as a SurveySegmenter).
enum class Segmenter { kCsc, kGraph };
inline constexpr ChoiceTable<Segmenter, 2> kSegmenterNames{
    {{Segmenter::kCsc, "csc"}, {Segmenter::kGraph, "graph"}}};
constexpr const auto& ChoiceNames(Segmenter) { return kSegmenterNames; }

// Defaults: the survey's own (core/survey/survey.hpp), written once there.
struct NavigationSurveyConfig {
  double tilt_step_deg{kPaperTiltStepDeg};
  std::vector<double> pans_deg{0.0};
  int settle_frames{SurveyOptions{}.settle_frames};
  double mosaic_focal_px{0.0};  // 0: the camera's focal length
  // Looking where the path goes (docs/navigation.md, "Looking where the path goes"): the
  // pans of a wide survey, taken instead of the plain one after a drive that turned by at
  // least wide_after_turn_deg (0: never), and once more at the same pose when a plain
  // survey found no patch (wide_after_no_patch), before the robot rotates.
  std::vector<double> wide_pans_deg{-40.0, 0.0, 40.0};
  double wide_after_turn_deg{0.0};
  bool wide_after_no_patch{false};

  template <class V>
  void VisitFields(V& v) {
    v.Field("wide_pans_deg", wide_pans_deg,
            {.doc = "pan angles of a wide survey (wide_after_turn_deg, wide_after_no_patch)",
             .unit = "deg",
             .min = -170,
             .max = 170,
             .min_items = 1,
             .max_items = 9});
    v.Field("wide_after_turn_deg", wide_after_turn_deg,
            {.doc = "a drive that turned by at least this is followed by a wide survey (0: "
                    "never)",
             .unit = "deg",
             .min = 0,
             .max = 180});
    v.Field("wide_after_no_patch", wide_after_no_patch,
            {.doc = "when a plain survey finds no patch, take a wide one at the same pose "
                    "before rotating"});
    v.Field("tilt_step_deg", tilt_step_deg,
            {.doc = "tilt step from the measuring pose up to horizontal",
             .unit = "deg",
             .min = 1,
             .max = 90});
    v.Field("pans_deg", pans_deg,
            {.doc = "pan angles at which every tilt is taken (the paper: [0])",
             .unit = "deg",
             .min = -170,
             .max = 170,
             .min_items = 1,
             .max_items = 9});
    v.Field("settle_frames", settle_frames,
            {.doc = "frames discarded after each pan/tilt move",
             .unit = "frames",
             .min = 0,
             .max = 30});
    v.Field("mosaic_focal_px", mosaic_focal_px,
            {.doc = "focal length of the mosaic's virtual camera; 0: the camera's",
             .unit = "px",
             .min = 0,
             .max = 1e5});
  }
};

// Defaults of the SNN and CSC keys: SnnOptions' and CscOptions' (core/survey/), written once
// there.
struct NavigationSegmentationConfig {
  Segmenter segmenter{Segmenter::kCsc};
  int snn_radius_px{SnnOptions{}.radius_px};
  SnnVariant snn_variant{SnnOptions{}.variant};
  int snn_iterations{SnnOptions{}.iterations};
  double value_rel_tol{CscOptions{}.value_rel_tol};
  double hue_tol{CscOptions{}.hue_tol};
  double saturation_tol{CscOptions{}.saturation_tol};
  int min_region_px{CscOptions{}.min_region_px};
  // Baseline graph segmentation (Felzenszwalb-Huttenlocher via cv::ximgproc).
  double graph_sigma{0.5};
  double graph_k{400.0};
  int graph_min_size{60};

  template <class V>
  void VisitFields(V& v) {
    v.Field("segmenter", segmenter,
            {.doc = "segmenter that drives the robot: the Colour Structure Code or the graph "
                    "baseline"});
    v.Field("snn_radius_px", snn_radius_px,
            {.doc = "half size of the SNN window", .unit = "px", .min = 1, .max = 7});
    v.Field("snn_variant", snn_variant,
            {.doc = "SNN groups: centrally symmetric pairs or four quarter-turn points"});
    v.Field("snn_iterations", snn_iterations, {.doc = "SNN passes", .min = 1, .max = 10});
    v.Field("value_rel_tol", value_rel_tol,
            {.doc = "CSC: brightness tolerance relative to brightness", .min = 0, .max = 1});
    v.Field("hue_tol", hue_tol,
            {.doc = "CSC: hue tolerance at full chroma (256 = full circle)", .min = 0, .max = 128});
    v.Field("saturation_tol", saturation_tol,
            {.doc = "CSC: saturation tolerance (0..255)", .min = 0, .max = 255});
    v.Field("min_region_px", min_region_px,
            {.doc = "regions smaller than this join their most similar neighbour",
             .unit = "px",
             .min = 0,
             .max = 1000000});
    v.Field(
        "graph_sigma", graph_sigma,
        {.doc = "baseline: Gaussian smoothing before the graph segmentation", .min = 0, .max = 10});
    v.Field("graph_k", graph_k,
            {.doc = "baseline: Felzenszwalb-Huttenlocher scale k",
             .min = 0,
             .min_exclusive = true,
             .max = 1e6});
    v.Field("graph_min_size", graph_min_size,
            {.doc = "baseline: minimum component size", .unit = "px", .min = 1, .max = 1000000});
  }
};

// navigation.degradation: what the robot does when the stripe cannot be seen (sun too
// strong for the laser, laser off): docs/navigation.md, "Graceful degradation".
struct NavigationDegradationConfig {
  int lost_after_frames{30};
  double min_stripe_fraction{0.3};
  double speed_fraction{0.5};
  int max_blind_rotations{3};

  template <class V>
  void VisitFields(V& v) {
    v.Field("lost_after_frames", lost_after_frames,
            {.doc = "drive frames in a row without a seen stripe after which the stripe is "
                    "lost (0: never)",
             .unit = "frames",
             .min = 0,
             .max = 100000});
    v.Field("min_stripe_fraction", min_stripe_fraction,
            {.doc = "a frame sees the stripe when at least this fraction of its rows hold a "
                    "stripe point",
             .min = 0,
             .max = 1});
    v.Field("speed_fraction", speed_fraction,
            {.doc = "forward speed while the stripe is lost, as a fraction of forward_speed_m_s",
             .min = 0,
             .min_exclusive = true,
             .max = 1});
    v.Field("max_blind_rotations", max_blind_rotations,
            {.doc = "rotations in a row while the stripe is lost before the robot stops "
                    "(stop: stripe_lost)",
             .min = 1,
             .max = 1000});
  }
};

// navigation.follow: the centre-line follower (core/navigation/path_follower.hpp,
// docs/navigation.md "Following the centre line"). Off: the paper's turn-in-place and
// straight drives.
struct NavigationFollowConfig {
  bool enabled{false};
  double lookahead_min_m{0.4};
  double lookahead_max_m{1.0};
  double min_turn_radius_m{0.8};
  double trace_length_m{3.0};
  double survey_reach_m{0.8};
  double max_drive_m{2.0};
  double side_pan_deg{40.0};
  double bend_bearing_deg{15.0};
  int max_search_rotations{4};

  template <class V>
  void VisitFields(V& v) {
    v.Field("enabled", enabled,
            {.doc = "steer along the traced centre line of the traversable region (pure "
                    "pursuit) while driving, instead of turning in place and driving straight"});
    v.Field("lookahead_min_m", lookahead_min_m,
            {.doc = "smallest pure-pursuit lookahead (the lookahead is the traced bend radius "
                    "within these bounds)",
             .unit = "m",
             .min = 0.1,
             .max = 5});
    v.Field("lookahead_max_m", lookahead_max_m,
            {.doc = "largest pure-pursuit lookahead", .unit = "m", .min = 0.1, .max = 10});
    v.Field("min_turn_radius_m", min_turn_radius_m,
            {.doc = "the traced centre line bends no tighter than this",
             .unit = "m",
             .min = 0.1,
             .max = 100});
    v.Field("trace_length_m", trace_length_m,
            {.doc = "longest centre line traced", .unit = "m", .min = 0.5, .max = 50});
    v.Field("survey_reach_m", survey_reach_m,
            {.doc = "a drive ends for a survey when the traced line reaches less far than this",
             .unit = "m",
             .min = 0.1,
             .max = 50});
    v.Field("max_drive_m", max_drive_m,
            {.doc = "longest drive between surveys", .unit = "m", .min = 0.1, .max = 100});
    v.Field("side_pan_deg", side_pan_deg,
            {.doc = "pan of the extra view toward a bend (and of the wide survey's outer views)",
             .unit = "deg",
             .min = 0,
             .max = 170});
    v.Field("bend_bearing_deg", bend_bearing_deg,
            {.doc = "the traced line's end direction beyond this (relative to the heading) adds "
                    "a view toward it to the next survey",
             .unit = "deg",
             .min = 0,
             .max = 180});
    v.Field("max_search_rotations", max_search_rotations,
            {.doc = "rotations in a row with no traversable region ahead before the robot "
                    "stops (stop: no_traversable_ahead)",
             .min = 1,
             .max = 1000});
  }
};

// What labels the survey's regions (the benchmark's variants, docs/navigation.md):
// roughness + colour (the paper: the measured region takes the measured roughness, the
// others their colour's remembered roughness), colour only (the region under the robot is
// taken as traversable at every survey, no roughness is used), roughness only (only the
// measured region and the cells measured under the laser are known).
enum class Labelling { kRoughnessColour, kColour, kRoughness };
inline constexpr ChoiceTable<Labelling, 3> kLabellingNames{
    {{Labelling::kRoughnessColour, "roughness_colour"},
     {Labelling::kColour, "colour"},
     {Labelling::kRoughness, "roughness"}}};
constexpr const auto& ChoiceNames(Labelling) { return kLabellingNames; }

struct NavigationConfig {
  bool enabled{false};
  Labelling labelling{Labelling::kRoughnessColour};
  // Robot and motion.
  double robot_width_m{0.40};
  double margin_m{0.10};
  double forward_speed_m_s{0.20};
  double turn_rate_deg_s{30.0};
  // Patch search (§4.2).
  double lookahead_m{1.5};
  double patch_depth_m{0.30};
  double drive_distance_m{1.5};
  // On a bend: a decision that turns by at least survey.wide_after_turn_deg drives this far
  // instead (0: drive_distance_m), so that the next survey comes before the bend's chord
  // leaves the path.
  double bend_drive_distance_m{0.0};
  double max_heading_change_deg{40.0};
  double heading_step_deg{2.0};
  double rotate_step_deg{30.0};
  double min_patch_score{0.85};
  double min_known_fraction{0.5};
  // Roughness -> traversable: std at the headline scale below the threshold is smooth.
  double headline_scale_m{0.10};
  double roughness_threshold_m{0.004};
  std::vector<std::string> traversable_classes{"smooth", "dirt"};
  int stop_after_rough_frames{8};
  // Colour memory across surveys.
  double colour_sigma{0.025};
  double min_belief_similarity{0.35};
  double unknown_traversability{0.3};
  // Map.
  double map_resolution_m{0.05};
  double map_range_m{3.0};
  double free_threshold{0.196};
  double occupied_threshold{0.65};
  // Run limits.
  int max_surveys{40};
  double max_distance_m{30.0};
  bool run_baseline{true};
  bool survey_details{false};
  NavigationSurveyConfig survey;
  NavigationSegmentationConfig segmentation;
  NavigationDegradationConfig degradation;
  NavigationFollowConfig follow;

  template <class V>
  void VisitFields(V& v) {
    v.Field("enabled", enabled, {.doc = "run the survey/segment/navigate loop (paper §4)"});
    v.Field("labelling", labelling,
            {.doc = "what labels the survey's regions: measured roughness + colour memory, "
                    "colour only, or roughness only"});
    v.Field("robot_width_m", robot_width_m,
            {.doc = "robot width", .unit = "m", .min = 0.05, .max = 5});
    v.Field("margin_m", margin_m,
            {.doc = "clearance each side of the robot the patch must add",
             .unit = "m",
             .min = 0,
             .max = 2});
    v.Field("forward_speed_m_s", forward_speed_m_s,
            {.doc = "speed while driving to the patch", .unit = "m/s", .min = 0.01, .max = 5});
    v.Field("turn_rate_deg_s", turn_rate_deg_s,
            {.doc = "turn rate in place", .unit = "deg/s", .min = 1, .max = 360});
    v.Field("lookahead_m", lookahead_m,
            {.doc = "distance of the patch searched for", .unit = "m", .min = 0.3, .max = 10});
    v.Field("patch_depth_m", patch_depth_m,
            {.doc = "extent of the patch along the heading", .unit = "m", .min = 0.05, .max = 3});
    v.Field("drive_distance_m", drive_distance_m,
            {.doc = "distance driven toward a patch before the next survey",
             .unit = "m",
             .min = 0.1,
             .max = 10});
    v.Field("bend_drive_distance_m", bend_drive_distance_m,
            {.doc = "drive after a turn of at least survey.wide_after_turn_deg (0: "
                    "drive_distance_m)",
             .unit = "m",
             .min = 0,
             .max = 100});
    v.Field("max_heading_change_deg", max_heading_change_deg,
            {.doc = "largest heading change searched", .unit = "deg", .min = 0, .max = 90});
    v.Field("heading_step_deg", heading_step_deg,
            {.doc = "step of the heading search", .unit = "deg", .min = 0.1, .max = 30});
    v.Field("rotate_step_deg", rotate_step_deg,
            {.doc = "rotation toward the most promising side when no patch is found",
             .unit = "deg",
             .min = 1,
             .max = 180});
    v.Field("min_patch_score", min_patch_score,
            {.doc = "mean traversability a patch needs", .min = 0, .max = 1});
    v.Field("min_known_fraction", min_known_fraction,
            {.doc = "fraction of a patch's cells that must have been seen", .min = 0, .max = 1});
    v.Field("headline_scale_m", headline_scale_m,
            {.doc = "scale whose roughness decides traversability",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 10});
    v.Field("roughness_threshold_m", roughness_threshold_m,
            {.doc = "roughness std at the headline scale below which ground is traversable",
             .unit = "m",
             .min = 0,
             .min_exclusive = true,
             .max = 1});
    v.Field("traversable_classes", traversable_classes,
            {.doc = "ground-truth classes scored as traversable",
             .choices = "smooth|dirt|grass|mulch|gravel|coarse_gravel|rough_paper",
             .min_items = 1});
    v.Field("stop_after_rough_frames", stop_after_rough_frames,
            {.doc = "consecutive rough measurements that stop a drive early (0: never)",
             .unit = "frames",
             .min = 0,
             .max = 1000});
    v.Field("colour_sigma", colour_sigma,
            {.doc = "colour distance scale of the region memory (chromaticity + log brightness)",
             .min = 0.001,
             .max = 10});
    v.Field("min_belief_similarity", min_belief_similarity,
            {.doc = "similarity below which a region stays unknown", .min = 0, .max = 1});
    v.Field("unknown_traversability", unknown_traversability,
            {.doc = "traversability given to ground of unknown roughness", .min = 0, .max = 1});
    v.Field("map_resolution_m", map_resolution_m,
            {.doc = "traversability grid cell", .unit = "m", .min = 0.005, .max = 1});
    v.Field("map_range_m", map_range_m,
            {.doc = "farthest ground (from the robot) a survey writes into the map",
             .unit = "m",
             .min = 0.5,
             .max = 50});
    v.Field("free_threshold", free_threshold,
            {.doc = "map_server free_thresh (occupancy below is free)", .min = 0, .max = 1});
    v.Field(
        "occupied_threshold", occupied_threshold,
        {.doc = "map_server occupied_thresh (occupancy above is occupied)", .min = 0, .max = 1});
    v.Field("max_surveys", max_surveys,
            {.doc = "surveys before the run stops", .min = 1, .max = 10000});
    v.Field("max_distance_m", max_distance_m,
            {.doc = "distance driven before the run stops", .unit = "m", .min = 0.1, .max = 10000});
    v.Field("run_baseline", run_baseline,
            {.doc = "also segment every mosaic with the OpenCV graph baseline and score it"});
    v.Field("survey_details", survey_details,
            {.doc = "also write every survey's mosaic and segmentations "
                    "(figures/survey_NNN.png) and its regions scored against the true classes "
                    "(regions.csv)"});
    v.Section("survey", survey, "pan/tilt survey and mosaic");
    v.Section("segmentation", segmentation, "SNN smoothing and segmentation");
    v.Section("degradation", degradation, "what the robot does when it cannot see the stripe");
    v.Section("follow", follow, "the centre-line follower (pure pursuit)");
  }

  // Cross-field rules; throws ConfigError naming the key.
  void Validate() const {
    if (free_threshold >= occupied_threshold)
      throw ConfigError("navigation.free_threshold",
                        "must be below occupied_threshold (" + std::to_string(occupied_threshold) +
                            "), got " + std::to_string(free_threshold));
    if (follow.lookahead_max_m < follow.lookahead_min_m)
      throw ConfigError("navigation.follow.lookahead_max_m",
                        "must be at least lookahead_min_m (" +
                            std::to_string(follow.lookahead_min_m) + "), got " +
                            std::to_string(follow.lookahead_max_m));
    if (patch_depth_m >= lookahead_m)
      throw ConfigError("navigation.patch_depth_m",
                        "must be below lookahead_m, got " + std::to_string(patch_depth_m));
  }
};

}  // namespace roughscan::core
