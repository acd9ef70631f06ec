#include "app/navigation_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include "app/backend.hpp"
#include "app/report.hpp"
#include "eval/scoring.hpp"
#include "core/survey/csc_segmenter.hpp"
#include "core/survey/mosaic.hpp"
#include "core/measure/multiscale_variance.hpp"
#include "core/navigation/navigator.hpp"
#include "core/measure/pipeline.hpp"
#include "core/navigation/region_labeller.hpp"
#include "core/survey/snn_filter.hpp"
#include "core/survey/survey.hpp"
#include "core/navigation/traversability_map.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 3.14159265358979323846 / 180.0;

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Robot-frame x where the first laser plane meets the ground on the robot's centre line:
// with the plane n_c . X_c = d in camera coordinates and X_c = R^T (X_r - t),
// n_r . X_r = d + n_r . t with n_r = R n_c; on the line y = z = 0, x = (d + n_r . t) / n_r.x.
double LaserAheadM(const core::Calibration& c) {
  const Eigen::Vector3d n = c.robot_from_camera.linear() * c.lasers[0].normal_camera;
  const double d = c.lasers[0].offset_m + n.dot(c.robot_from_camera.translation());
  return std::abs(n.x()) > 1e-9 ? d / n.x() : 0.27;
}

// A segmentation from a label image (the baseline's output): mean colours and boxes.
void SegmentationFromLabels(const cv::Mat& bgr, const cv::Mat& labels, core::Segmentation& out) {
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  out.labels = labels;
  out.regions.assign(static_cast<std::size_t>(max_label) + 1, core::Segmentation::Region{});
  std::vector<cv::Point> lo(out.regions.size(), {bgr.cols, bgr.rows}),
      hi(out.regions.size(), {-1, -1});
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const int l = labels.at<std::int32_t>(y, x);
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      auto& r = out.regions[l];
      r.pixels += 1;
      r.mean_bgr += cv::Vec3d(p[0], p[1], p[2]);
      lo[l] = {std::min(lo[l].x, x), std::min(lo[l].y, y)};
      hi[l] = {std::max(hi[l].x, x), std::max(hi[l].y, y)};
    }
  for (std::size_t r = 0; r < out.regions.size(); ++r) {
    if (out.regions[r].pixels == 0) continue;
    out.regions[r].mean_bgr *= 1.0 / out.regions[r].pixels;
    out.regions[r].bbox = cv::Rect(lo[r], hi[r] + cv::Point(1, 1));
  }
}

// Region mean colours painted back: the paper's Fig. 5b.
cv::Mat PaintRegions(const core::Segmentation& seg) {
  cv::Mat img(seg.labels.size(), CV_8UC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3d m = seg.regions[seg.labels.at<std::int32_t>(y, x)].mean_bgr;
      img.at<cv::Vec3b>(y, x) =
          cv::Vec3b(cv::saturate_cast<std::uint8_t>(m[0]), cv::saturate_cast<std::uint8_t>(m[1]),
                    cv::saturate_cast<std::uint8_t>(m[2]));
    }
  return img;
}

// Ground beyond the terrain's edge has no true class (the sim renders no ground there).
bool InsideWorld(const sim::World& world, const Eigen::Vector2d& w) {
  const auto& size = world.config().size_m;
  return w.x() >= 0 && w.x() <= size[0] && std::abs(w.y()) <= 0.5 * size[1];
}

struct PixelScore {
  std::int64_t pixels = 0;
  std::int64_t correct = 0;
  std::int64_t truly_traversable = 0;    // of `pixels`
  std::int64_t traversable_found = 0;    // of those, predicted traversable
  std::int64_t untraversable_found = 0;  // truly untraversable, predicted so
  void Add(const PixelScore& o) {
    pixels += o.pixels;
    correct += o.correct;
    truly_traversable += o.truly_traversable;
    traversable_found += o.traversable_found;
    untraversable_found += o.untraversable_found;
  }
  double Accuracy() const { return pixels ? double(correct) / pixels : kNaN; }
  double TraversableRecall() const {
    return truly_traversable ? double(traversable_found) / truly_traversable : kNaN;
  }
  double UntraversableRecall() const {
    const std::int64_t n = pixels - truly_traversable;
    return n ? double(untraversable_found) / n : kNaN;
  }
};

// One row of navigation.csv: what a survey saw and what the navigator decided.
struct SurveyLogRow {
  int survey = 0;
  std::int64_t frame = 0;
  core::Pose2 pose;
  std::string true_class;
  double measured_std_m = kNaN;
  double bottom_traversability = kNaN;
  int regions = 0;
  int memory_entries = 0;
  double best_score = kNaN;
  int qualifying = 0;
  bool drive = false;
  double heading_change_rad = 0.0;
  double patch_score = kNaN;
  double pixel_accuracy = kNaN;
};

std::string SurveyLogCsv(const std::vector<SurveyLogRow>& rows) {
  std::ostringstream os;
  os << "survey,frame,x_m,y_m,heading_deg,true_class,measured_std_m,bottom_traversability,"
        "regions,memory_entries,best_patch_score,qualifying_headings,decision,"
        "heading_change_deg,patch_score,traversable_pixel_accuracy\n";
  const auto num = [&](double v) {
    if (std::isfinite(v)) os << v;
    os << ',';
  };
  for (const SurveyLogRow& r : rows) {
    os << r.survey << ',' << r.frame << ',';
    num(r.pose.x_m);
    num(r.pose.y_m);
    num(r.pose.heading_rad / kDeg);
    os << r.true_class << ',';
    num(r.measured_std_m);
    num(r.bottom_traversability);
    os << r.regions << ',' << r.memory_entries << ',';
    num(r.best_score);
    os << r.qualifying << ',' << (r.drive ? "drive" : "rotate") << ',';
    num(r.heading_change_rad / kDeg);
    num(r.patch_score);
    if (std::isfinite(r.pixel_accuracy)) os << r.pixel_accuracy;
    os << '\n';
  }
  return os.str();
}

// Traversable-label accuracy over mosaic pixels (every second row and column) whose
// flat-earth ground point lies ahead within `range_m`: predicted belief > 0.5 against the
// world's true class at that point.
// Visits every second mosaic pixel whose flat-earth ground point lies ahead within
// `range_m` and inside the world, with its segment label and true traversability.
template <class Visit>
void ForEachScoredGroundPixel(const core::Mosaic& mosaic, const core::Segmentation& seg,
                              const core::Pose2& pose, double range_m, const sim::World& world,
                              const std::set<core::SurfaceClass>& traversable, Visit&& visit) {
  for (int v = 0; v < mosaic.bgr.rows; v += 2)
    for (int u = 0; u < mosaic.bgr.cols; u += 2) {
      if (!mosaic.valid.at<std::uint8_t>(v, u)) continue;
      Eigen::Vector3d p;
      if (!mosaic.GroundPoint(u, v, p) || p.x() <= 0 || p.head<2>().norm() > range_m) continue;
      const Eigen::Vector2d w = core::WorldFromRobot(pose, p.head<2>());
      if (!InsideWorld(world, w)) continue;
      visit(seg.labels.at<std::int32_t>(v, u), traversable.count(world.ClassAt(w.x(), w.y())) > 0);
    }
}

PixelScore ScoreTraversablePixels(const core::Mosaic& mosaic, const core::Segmentation& seg,
                                  const std::vector<core::RegionBelief>& beliefs,
                                  const core::Pose2& pose, double range_m, const sim::World& world,
                                  const std::set<core::SurfaceClass>& traversable) {
  PixelScore s;
  ForEachScoredGroundPixel(mosaic, seg, pose, range_m, world, traversable,
                           [&](int label, bool truth) {
                             const bool predicted = beliefs[label].traversability > 0.5;
                             ++s.pixels;
                             s.correct += truth == predicted;
                             s.truly_traversable += truth;
                             s.traversable_found += truth && predicted;
                             s.untraversable_found += !truth && !predicted;
                           });
  return s;
}

// Per region of one survey: pixels on the ground ahead within range and how many of them
// are truly traversable (the same sampling as ScoreTraversablePixels).
void RegionTruth(const core::Mosaic& mosaic, const core::Segmentation& seg, const core::Pose2& pose,
                 double range_m, const sim::World& world,
                 const std::set<core::SurfaceClass>& traversable, std::vector<int>& ground,
                 std::vector<int>& truly_traversable) {
  ground.assign(seg.regions.size(), 0);
  truly_traversable.assign(seg.regions.size(), 0);
  ForEachScoredGroundPixel(mosaic, seg, pose, range_m, world, traversable,
                           [&](int label, bool truth) {
                             ++ground[label];
                             truly_traversable[label] += truth;
                           });
}

// Signed offset of (x, y) from the centre of the traversable band at this x (scanning the
// class map across the travel direction); NaN when there is none within 3 m.
double CrossTrackError(const sim::World& world, double x, double y,
                       const std::set<core::SurfaceClass>& traversable) {
  constexpr double kStep = 0.01, kSpan = 3.0;
  double best = kNaN;
  double start = kNaN;
  for (double dy = -kSpan; dy <= kSpan + kStep; dy += kStep) {
    const bool in = dy <= kSpan && traversable.count(world.ClassAt(x, y + dy)) > 0;
    if (in && std::isnan(start)) start = dy;
    if (!in && !std::isnan(start)) {
      const double centre = 0.5 * (start + dy - kStep);
      if (std::isnan(best) || std::abs(centre) < std::abs(best)) best = centre;
      start = kNaN;
    }
  }
  return std::isnan(best) ? kNaN : std::abs(best);
}

// Colours of the true classes for the top view.
cv::Vec3b ClassColour(core::SurfaceClass c) {
  switch (c) {
    case core::SurfaceClass::kDirt:
      return {70, 110, 150};
    case core::SurfaceClass::kGrass:
      return {50, 140, 60};
    case core::SurfaceClass::kGravel:
    case core::SurfaceClass::kCoarseGravel:
      return {150, 150, 150};
    case core::SurfaceClass::kSmooth:
      return {200, 200, 200};
    case core::SurfaceClass::kMulch:
      return {30, 50, 90};
    default:
      return {0, 0, 0};
  }
}

// Everything the figures need from the first survey that led to a drive (or the first
// survey when none did).
struct FigureSurvey {
  bool taken = false;
  bool drove = false;
  std::size_t trajectory_from = 0;  // first trajectory point after the survey
  core::Mosaic mosaic;
  core::Segmentation csc, graph;
  cv::Rect bottom_rect;
  std::vector<cv::Point> patch_polygon;
  core::Pose2 pose;
};

void WriteFigures(const fs::path& dir, const FigureSurvey& fig,
                  const std::vector<Eigen::Vector2d>& trajectory,
                  const core::TraversabilityMap& map, const sim::World* world,
                  const std::set<core::SurfaceClass>& traversable) {
  fs::create_directories(dir);
  if (fig.taken) {
    // (a) Mosaic with the trajectory that followed, projected from the survey pose.
    cv::Mat mosaic = fig.mosaic.bgr.clone();
    std::vector<cv::Point> line;
    for (std::size_t i = fig.trajectory_from; i < trajectory.size(); ++i) {
      const Eigen::Vector2d r = core::RobotFromWorld(fig.pose, trajectory[i]);
      cv::Point2d px;
      if (r.x() <= 0.05 || !fig.mosaic.PixelOf({r.x(), r.y(), 0}, px)) continue;
      if (px.x < -1000 || px.y < -1000 || px.x > 5000 || px.y > 5000) continue;
      line.emplace_back(cvRound(px.x), cvRound(px.y));
    }
    if (line.size() > 1) cv::polylines(mosaic, line, false, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    cv::imwrite((dir / "navigation_mosaic.png").string(), mosaic);
    // (b) Segmentations with region mean colours, the measured (bottom) rectangle and the
    // chosen patch (top); CSC left, the graph baseline right.
    cv::Mat csc = PaintRegions(fig.csc);
    cv::Mat graph = fig.graph.labels.empty() ? cv::Mat(csc.size(), CV_8UC3, cv::Scalar::all(0))
                                             : PaintRegions(fig.graph);
    for (cv::Mat* m : {&csc, &graph}) {
      cv::rectangle(*m, fig.bottom_rect, cv::Scalar(0, 255, 255), 2);
      if (fig.patch_polygon.size() == 4)
        cv::polylines(*m, fig.patch_polygon, true, cv::Scalar(255, 255, 0), 2, cv::LINE_AA);
    }
    cv::Mat both;
    cv::hconcat(csc, graph, both);
    cv::putText(both, "CSC", {8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7, cv::Scalar(255, 255, 255), 2);
    cv::putText(both, "graph baseline", {csc.cols + 8, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.7,
                cv::Scalar(255, 255, 255), 2);
    cv::imwrite((dir / "navigation_segmentation.png").string(), both);
  }
  // (c) Top view: true classes (left) and the traversability map (right), with the
  // trajectory; x to the right, y up, 2 cells per map cell.
  const int scale = 2;
  const int w = map.width() * scale, h = map.height() * scale;
  cv::Mat truth(h, w, CV_8UC3, cv::Scalar::all(0));
  if (world) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const Eigen::Vector2d p =
            map.origin() + map.resolution_m() / scale * Eigen::Vector2d(x + 0.5, h - 1 - y + 0.5);
        truth.at<cv::Vec3b>(y, x) = ClassColour(world->ClassAt(p.x(), p.y()));
      }
  }
  cv::Mat occupancy;
  cv::resize(map.ToImage(), occupancy, {w, h}, 0, 0, cv::INTER_NEAREST);
  cv::cvtColor(occupancy, occupancy, cv::COLOR_GRAY2BGR);
  std::vector<cv::Point> path;
  for (const Eigen::Vector2d& p : trajectory) {
    const Eigen::Vector2d c = (p - map.origin()) / map.resolution_m() * scale;
    path.emplace_back(cvRound(c.x()), h - 1 - cvRound(c.y()));
  }
  for (cv::Mat* m : {&truth, &occupancy})
    if (path.size() > 1) cv::polylines(*m, path, false, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  cv::Mat top;
  cv::vconcat(truth, occupancy, top);
  cv::imwrite((dir / "navigation_topview.png").string(), top);
  (void)traversable;
}

}  // namespace

RunOutcome RunNavigation(const Scenario& scenario, const RunOptions& options) {
  const core::NavigationConfig& nav = scenario.navigation;
  const core::Calibration scenario_calibration = CalibrationFor(scenario);
  Backend backend = MakeBackend(scenario, scenario_calibration);
  const core::Calibration calibration =
      PipelineCalibration(scenario, backend, scenario_calibration);
  if (!backend.platform) throw std::runtime_error("navigation needs a backend that can drive");
  core::SensorHead& head = *backend.head;
  core::Platform& platform = *backend.platform;
  const sim::World* world = backend.world.get();
  const double fps = scenario.sensor.camera.fps;

  std::set<core::SurfaceClass> traversable;
  for (const std::string& name : nav.traversable_classes)
    traversable.insert(core::ParseSurfaceClass(name).value_or(core::SurfaceClass::kUnknown));

  // The measuring core and its scoring, as in a plain run.
  core::RoughnessPipeline pipeline(calibration, scenario.processing);
  core::MultiscaleVariance truth_variance(scenario.processing.scales_m,
                                          core::ParseDetrend(scenario.processing.detrend));
  core::MultiscaleResult truth_result;
  eval::Scorer scorer(scenario.processing.scales_m, scenario.processing.running_average_frames);
  const auto& scales = scenario.processing.scales_m;
  std::size_t headline = 0;
  for (std::size_t k = 0; k < scales.size(); ++k)
    if (std::abs(scales[k] - nav.headline_scale_m) <
        std::abs(scales[headline] - nav.headline_scale_m))
      headline = k;

  // Survey -> mosaic -> SNN -> CSC (and the baseline) -> labels -> map -> navigator.
  core::SurveyOptions survey_options;
  survey_options.tilt_step_rad = nav.survey.tilt_step_deg * kDeg;
  survey_options.pans_rad.clear();
  for (double p : nav.survey.pans_deg) survey_options.pans_rad.push_back(p * kDeg);
  survey_options.settle_frames = nav.survey.settle_frames;
  core::Survey survey(head, survey_options);
  core::MosaicBuilder mosaic_builder(calibration, {.focal_px = nav.survey.mosaic_focal_px});
  core::SnnOptions snn;
  snn.radius_px = nav.segmentation.snn_radius_px;
  snn.iterations = nav.segmentation.snn_iterations;
  snn.variant = nav.segmentation.snn_variant == "four-point" ? core::SnnVariant::kFourPoint
                                                             : core::SnnVariant::kPairwise;
  core::CscOptions csc_options;
  csc_options.value_rel_tol = nav.segmentation.value_rel_tol;
  csc_options.hue_tol = nav.segmentation.hue_tol;
  csc_options.saturation_tol = nav.segmentation.saturation_tol;
  csc_options.min_region_px = nav.segmentation.min_region_px;
  core::CscSegmenter csc(csc_options);
  cv::Ptr<cv::ximgproc::segmentation::GraphSegmentation> graph;
  if (nav.run_baseline || nav.segmentation.segmenter == "graph")
    graph = cv::ximgproc::segmentation::createGraphSegmentation(
        nav.segmentation.graph_sigma, nav.segmentation.graph_k, nav.segmentation.graph_min_size);
  const core::RegionLabellerOptions labeller_options{
      .roughness_threshold_m = nav.roughness_threshold_m,
      .colour_sigma = nav.colour_sigma,
      .min_belief_similarity = nav.min_belief_similarity,
      .unknown_traversability = nav.unknown_traversability};
  core::RegionLabeller labeller(labeller_options), baseline_labeller(labeller_options);
  const double size_x = scenario.terrain.size_m[0], size_y = scenario.terrain.size_m[1];
  core::TraversabilityMap map(0.0, -0.5 * size_y, size_x, 0.5 * size_y,
                              {.resolution_m = nav.map_resolution_m,
                               .range_m = nav.map_range_m,
                               .free_threshold = nav.free_threshold,
                               .occupied_threshold = nav.occupied_threshold});
  core::Navigator navigator(core::NavigatorOptions::FromConfig(nav));
  const double laser_ahead_m = LaserAheadM(calibration);

  // Run state and scores.
  std::int64_t frames = 0;
  double followed_m = 0.0, driven_m = 0.0, off_path_run_m = 0.0;
  bool left_path = false, reached_end = false, turned_back = false, stop = false;
  // The path runs along +x to the far edge of the world. Its end for the score: the patch
  // searched 1.5 m ahead would lie beyond the world's edge (where the survey sees no
  // ground), i.e. within lookahead + half a patch depth of it.
  const double end_x = size_x - nav.lookahead_m - 0.5 * nav.patch_depth_m;
  double max_x = -std::numeric_limits<double>::infinity();
  std::int64_t drive_frames = 0, on_path_frames = 0;
  std::vector<double> cross_track;
  std::vector<Eigen::Vector2d> trajectory;
  PixelScore csc_pixels, graph_pixels;
  std::vector<double> step_ms, csc_ms, graph_ms, csc_regions, graph_regions;
  int surveys = 0, drives = 0, rotations = 0;
  core::Frame frame;
  FigureSurvey figure;
  std::vector<core::SurveyView> views;
  core::Mosaic mosaic;
  cv::Mat smooth, graph_labels;
  core::Segmentation seg, graph_seg;
  std::vector<double> true_height, truth_span(scales.size());
  std::vector<SurveyLogRow> survey_log;
  std::string region_log =
      "survey,region,pixels,ground_samples,traversable_fraction,mean_b,mean_g,mean_r,"
      "similarity,traversability,memory_index,measured\n";
  double travel_heading = core::Navigator::kNoTravelHeading;  // of the last drive
  double previous_rotation = 0.0;  // heading change of the last decision when a rotation

  const auto pose_now = [&] { return platform.Odometry().value_or(core::Pose2{}); };
  const auto capture = [&]() {
    if (frames >= scenario.frames || !head.Capture(frame)) {
      stop = true;
      return false;
    }
    ++frames;
    return true;
  };

  // Drives `distance_m` straight ahead measuring roughness; returns the last full
  // running-average std at the headline scale (NaN when the average never filled).
  const auto drive = [&](double distance_m) {
    platform.SetVelocity(nav.forward_speed_m_s, 0.0);
    pipeline.Reset();
    const int n =
        std::max(1, static_cast<int>(std::lround(distance_m / nav.forward_speed_m_s * fps)));
    int measured = 0, rough_run = 0;
    double last_std = kNaN;
    core::Pose2 previous = backend.simulator ? backend.simulator->truth().pose : pose_now();
    bool have_previous = false;
    for (int i = 0; i < n && !stop; ++i) {
      const auto render_start = std::chrono::steady_clock::now();
      if (!capture()) break;
      const double render_ms = MsSince(render_start);
      const auto core_start = std::chrono::steady_clock::now();
      const core::FrameResult& result = pipeline.Step(frame);
      const double core_ms = MsSince(core_start);
      // Truth for the standard report (as a plain run scores it).
      eval::RowScore rows;
      double distance = kNaN, shift = kNaN;
      std::string true_class = "unknown";
      std::vector<double> span;
      core::Pose2 truth_pose = pose_now();
      if (backend.simulator) {
        const sim::GroundTruth& truth = backend.simulator->truth();
        truth_pose = truth.pose;
        distance = truth.distance_m;
        shift = truth.true_shift_px;
        true_class = std::string(core::SurfaceClassName(truth.class_under_stripe));
        std::fill(truth_span.begin(), truth_span.end(), kNaN);
        for (std::size_t s = 0; s < result.profiles.size() && s < truth.stripes.size(); ++s) {
          const eval::RowScore r = eval::ScoreRows(result.profiles[s], truth.stripes[s]);
          rows.visible += r.visible;
          rows.detected += r.detected;
          rows.compared += r.compared;
          rows.sum_sq_height_error_m2 += r.sum_sq_height_error_m2;
        }
        if (result.has_measurement && !result.profiles.empty()) {
          backend.simulator->TrueProfile(0, result.profiles[0].lateral_m, true_height);
          truth_variance.Compute(result.profiles[0].lateral_m, true_height, truth_result);
          truth_span = truth_result.variance_m2;
        }
        span = truth_span;
      }
      scorer.Add(result, frame.index, frame.time_s, distance, span, rows,
                 backend.simulator != nullptr, shift, true_class, core_ms, render_ms);

      // Closed loop: a full running average labels the ground under the stripe.
      if (result.has_measurement) ++measured;
      if (measured >= scenario.processing.running_average_frames &&
          headline < result.average_variance_m2.size() &&
          std::isfinite(result.average_variance_m2[headline])) {
        last_std = std::sqrt(result.average_variance_m2[headline]);
        const core::Pose2 pose = pose_now();
        const Eigen::Vector2d stripe = core::WorldFromRobot(pose, {laser_ahead_m, 0.0});
        cv::Vec3d colour;
        if (map.ColourAt(stripe, colour)) {
          labeller.Remember(colour, last_std, core::SurfaceClass::kUnknown);
          baseline_labeller.Remember(colour, last_std, core::SurfaceClass::kUnknown);
        }
        map.ObserveMeasured(stripe, pose.heading_rad, 0.1, labeller.TraversabilityOf(last_std));
        rough_run = last_std > nav.roughness_threshold_m ? rough_run + 1 : 0;
      }

      // Path scores from the true pose.
      if (have_previous) {
        const double step =
            std::hypot(truth_pose.x_m - previous.x_m, truth_pose.y_m - previous.y_m);
        driven_m += step;
        const bool on = world == nullptr ||
                        traversable.count(world->ClassAt(truth_pose.x_m, truth_pose.y_m)) > 0;
        ++drive_frames;
        on_path_frames += on;
        if (!on) left_path = true;
        // Turned back: 0.5 m behind the farthest x reached (the path never turns back).
        if (truth_pose.x_m < max_x - 0.5) turned_back = true;
        if (!left_path && !turned_back) followed_m += step;
        off_path_run_m = on ? 0.0 : off_path_run_m + step;
        if (world)
          cross_track.push_back(
              CrossTrackError(*world, truth_pose.x_m, truth_pose.y_m, traversable));
      }
      previous = truth_pose;
      have_previous = true;
      trajectory.emplace_back(truth_pose.x_m, truth_pose.y_m);
      max_x = std::max(max_x, truth_pose.x_m);
      if (truth_pose.x_m > end_x && !left_path) reached_end = true;
      if (reached_end || turned_back || off_path_run_m > 1.5 || driven_m >= nav.max_distance_m ||
          std::abs(truth_pose.y_m) > 0.5 * size_y - 0.5 || truth_pose.x_m < 0.3)
        stop = true;
      if (nav.stop_after_rough_frames > 0 && rough_run >= nav.stop_after_rough_frames) break;
    }
    platform.SetVelocity(0.0, 0.0);
    return last_std;
  };

  // Turns in place by `angle` at the configured rate (frames rendered, not measured).
  const auto turn = [&](double angle) {
    const double rate = nav.turn_rate_deg_s * kDeg;
    const int n = static_cast<int>(std::ceil(std::abs(angle) / (rate / fps) - 1e-9));
    if (n <= 0) return;
    platform.SetVelocity(0.0, angle * fps / n);
    for (int i = 0; i < n && !stop; ++i) capture();
    platform.SetVelocity(0.0, 0.0);
  };

  // The robot measures the ground in front first, then the loop: survey, decide, act.
  double measured_std = drive(nav.drive_distance_m * 0.5);
  travel_heading = pose_now().heading_rad;
  while (!stop && surveys < nav.max_surveys) {
    platform.SetVelocity(0.0, 0.0);
    if (core::Status s = survey.Run(views); !s.ok) throw std::runtime_error("survey: " + s.message);
    frames += static_cast<std::int64_t>(views.size()) * (1 + nav.survey.settle_frames);
    ++surveys;
    const core::Pose2 pose = pose_now();
    const auto step_start = std::chrono::steady_clock::now();
    mosaic_builder.Build(views, mosaic);
    core::SnnFilter(mosaic.bgr, smooth, snn);
    const auto csc_start = std::chrono::steady_clock::now();
    csc.Segment(smooth, seg);
    csc_ms.push_back(MsSince(csc_start));
    // The measured patch: ground around the stripe, 0.2 m wide.
    cv::Point2d a, b;
    mosaic.PixelOf({laser_ahead_m - 0.10, 0.10, 0}, a);
    mosaic.PixelOf({laser_ahead_m + 0.05, -0.10, 0}, b);
    const cv::Rect bottom(cv::Point(cvRound(std::min(a.x, b.x)), cvRound(std::min(a.y, b.y))),
                          cv::Point(cvRound(std::max(a.x, b.x)), cvRound(std::max(a.y, b.y))));
    const bool use_graph = nav.segmentation.segmenter == "graph";
    std::vector<core::RegionBelief> beliefs, graph_beliefs;
    if (!use_graph) {
      beliefs = labeller.Label(seg, bottom, measured_std, core::SurfaceClass::kUnknown);
    }
    double graph_step_ms = 0.0;
    if (graph) {
      const auto graph_start = std::chrono::steady_clock::now();
      graph->processImage(smooth, graph_labels);
      SegmentationFromLabels(smooth, graph_labels, graph_seg);
      graph_step_ms = MsSince(graph_start);
      graph_ms.push_back(graph_step_ms);
      graph_beliefs =
          baseline_labeller.Label(graph_seg, bottom, measured_std, core::SurfaceClass::kUnknown);
      graph_regions.push_back(static_cast<double>(graph_seg.regions.size()));
    }
    const core::Segmentation& drive_seg = use_graph ? graph_seg : seg;
    const std::vector<core::RegionBelief>& drive_beliefs = use_graph ? graph_beliefs : beliefs;
    map.IntegrateSurvey(mosaic, drive_seg, drive_beliefs, pose);
    const core::NavigationDecision decision =
        navigator.Decide(map, pose, previous_rotation, travel_heading);
    step_ms.push_back(MsSince(step_start) - (use_graph ? 0.0 : graph_step_ms));
    csc_regions.push_back(static_cast<double>(seg.regions.size()));
    SurveyLogRow log;
    log.survey = surveys;
    log.frame = frames;
    log.pose = pose;
    log.true_class =
        world ? std::string(core::SurfaceClassName(world->ClassAt(pose.x_m, pose.y_m))) : "";
    log.measured_std_m = measured_std;
    if (const int r = core::RegionLabeller::RegionInRect(drive_seg, bottom); r >= 0)
      log.bottom_traversability = drive_beliefs[r].traversability;
    log.regions = static_cast<int>(drive_seg.regions.size());
    log.memory_entries =
        static_cast<int>((use_graph ? baseline_labeller : labeller).memory().size());
    for (const core::PatchScore& p : navigator.ScoreHeadings(map, pose)) {
      if (p.known_fraction >= navigator.options().min_known_fraction &&
          (std::isnan(log.best_score) || p.score > log.best_score))
        log.best_score = p.score;
      log.qualifying += p.qualifies;
    }
    log.drive = decision.kind == core::NavigationDecision::Kind::kDrive;
    log.heading_change_rad = decision.heading_change_rad;
    if (log.drive) log.patch_score = decision.patch_score;

    // Score the labels of this survey against the true classes.
    if (world) {
      if (!use_graph) {
        const PixelScore s = ScoreTraversablePixels(mosaic, seg, beliefs, pose, nav.map_range_m,
                                                    *world, traversable);
        csc_pixels.Add(s);
        if (s.pixels) log.pixel_accuracy = static_cast<double>(s.correct) / s.pixels;
      }
      if (graph) {
        const PixelScore s = ScoreTraversablePixels(mosaic, graph_seg, graph_beliefs, pose,
                                                    nav.map_range_m, *world, traversable);
        graph_pixels.Add(s);
      }
    }
    survey_log.push_back(log);
    if (nav.survey_details && world) {
      // One row per region with ground pixels: what the labeller believed, against truth.
      std::vector<int> ground, truly;
      RegionTruth(mosaic, seg, pose, nav.map_range_m, *world, traversable, ground, truly);
      for (std::size_t r = 0; r < seg.regions.size() && !beliefs.empty(); ++r) {
        if (ground[r] == 0) continue;
        const cv::Vec3d c = seg.regions[r].mean_bgr;
        char line[256];
        std::snprintf(line, sizeof line, "%d,%zu,%d,%d,%.4f,%.1f,%.1f,%.1f,%.4f,%.4f,%d,%d\n",
                      surveys, r, seg.regions[r].pixels, ground[r],
                      static_cast<double>(truly[r]) / ground[r], c[0], c[1], c[2],
                      beliefs[r].similarity, beliefs[r].traversability, beliefs[r].memory_index,
                      beliefs[r].measured ? 1 : 0);
        region_log += line;
      }
    }
    if (nav.survey_details && options.figures) {
      // Mosaic | CSC regions | baseline regions, the measured rectangle in yellow.
      cv::Mat csc_img = PaintRegions(seg);
      cv::Mat graph_img = graph_seg.labels.empty()
                              ? cv::Mat(csc_img.size(), CV_8UC3, cv::Scalar::all(0))
                              : PaintRegions(graph_seg);
      cv::Mat row;
      cv::hconcat(std::vector<cv::Mat>{mosaic.bgr, csc_img, graph_img}, row);
      cv::rectangle(row, bottom, cv::Scalar(0, 255, 255), 2);
      char name[32];
      std::snprintf(name, sizeof name, "survey_%03d.png", surveys);
      fs::create_directories(options.out_dir / "figures");
      cv::imwrite((options.out_dir / "figures" / name).string(), row);
    }
    const bool drives_now = decision.kind == core::NavigationDecision::Kind::kDrive;
    if (!figure.taken || (!figure.drove && drives_now)) {
      figure.taken = true;
      figure.drove = drives_now;
      figure.trajectory_from = trajectory.size();
      figure.patch_polygon.clear();
      figure.mosaic = mosaic;
      figure.mosaic.bgr = mosaic.bgr.clone();
      figure.csc = seg;
      figure.csc.labels = seg.labels.clone();
      figure.graph = graph_seg;
      if (!graph_seg.labels.empty()) figure.graph.labels = graph_seg.labels.clone();
      figure.bottom_rect = bottom;
      figure.pose = pose;
      if (decision.kind == core::NavigationDecision::Kind::kDrive) {
        for (const Eigen::Vector2d& c : navigator.PatchCorners(decision.heading_change_rad)) {
          cv::Point2d px;
          if (mosaic.PixelOf({c.x(), c.y(), 0}, px))
            figure.patch_polygon.emplace_back(cvRound(px.x), cvRound(px.y));
        }
      }
    }

    // Act: turn toward the patch and drive, or rotate toward the promising side.
    turn(decision.heading_change_rad);
    previous_rotation =
        decision.kind == core::NavigationDecision::Kind::kRotate ? decision.heading_change_rad : 0;
    if (decision.kind == core::NavigationDecision::Kind::kDrive) {
      travel_heading = pose.heading_rad + decision.heading_change_rad;
      ++drives;
      measured_std = drive(decision.distance_m);
    } else {
      ++rotations;
      measured_std = kNaN;  // the ground in front has not been measured
    }
  }

  // Reports: the plain run report plus the navigation and survey sections.
  RunOutcome outcome;
  outcome.scores = scorer.Finish();
  outcome.report = BuildReport(scenario, outcome.scores);
  Json& n = outcome.report["navigation"];
  n["distance_followed_m"] = JsonNumber(followed_m);
  n["on_path_fraction"] =
      JsonNumber(drive_frames ? static_cast<double>(on_path_frames) / drive_frames : kNaN);
  double ct_sum = 0, ct_max = 0;
  int ct_n = 0;
  for (double e : cross_track)
    if (std::isfinite(e)) {
      ct_sum += e;
      ct_max = std::max(ct_max, e);
      ++ct_n;
    }
  n["cross_track_error_mean_m"] = JsonNumber(ct_n ? ct_sum / ct_n : kNaN);
  n["cross_track_error_max_m"] = JsonNumber(ct_n ? ct_max : kNaN);
  n["reached_path_end"] = reached_end && !left_path;
  n["left_path"] = left_path;
  n["turned_back"] = turned_back;
  n["path_end_x_m"] = JsonNumber(end_x);
  n["driven_m"] = JsonNumber(driven_m);
  n["surveys"] = surveys;
  n["drives"] = drives;
  n["rotations"] = rotations;
  n["frames"] = frames;
  n["survey_step_ms_median"] = JsonNumber(MedianOf(step_ms));
  n["segmenter"] = nav.segmentation.segmenter;
  n["colour_memory_entries"] = labeller.memory().size();
  Json memory = Json::array();
  for (const core::ColourMemoryEntry& e : labeller.memory())
    memory.push_back({{"mean_bgr", {e.mean_bgr[0], e.mean_bgr[1], e.mean_bgr[2]}},
                      {"roughness_m", JsonNumber(e.roughness_m)},
                      {"observations", e.observations}});
  n["colour_memory"] = memory;
  Json& sv = outcome.report["survey"];
  sv["traversable_pixel_accuracy"] = JsonNumber(
      csc_pixels.pixels ? static_cast<double>(csc_pixels.correct) / csc_pixels.pixels : kNaN);
  sv["pixels_scored"] = csc_pixels.pixels;
  sv["traversable_recall"] = JsonNumber(csc_pixels.TraversableRecall());
  sv["untraversable_recall"] = JsonNumber(csc_pixels.UntraversableRecall());
  sv["traversable_pixel_share"] = JsonNumber(
      csc_pixels.pixels ? double(csc_pixels.truly_traversable) / csc_pixels.pixels : kNaN);
  sv["csc_ms_median"] = JsonNumber(MedianOf(csc_ms));
  sv["csc_regions_median"] = JsonNumber(MedianOf(csc_regions));
  sv["mosaic_size_px"] = {mosaic.bgr.cols, mosaic.bgr.rows};
  if (graph) {
    sv["baseline"] = "opencv ximgproc graph segmentation";
    sv["baseline_traversable_pixel_accuracy"] = JsonNumber(
        graph_pixels.pixels ? static_cast<double>(graph_pixels.correct) / graph_pixels.pixels
                            : kNaN);
    sv["baseline_traversable_recall"] = JsonNumber(graph_pixels.TraversableRecall());
    sv["baseline_untraversable_recall"] = JsonNumber(graph_pixels.UntraversableRecall());
    sv["baseline_ms_median"] = JsonNumber(MedianOf(graph_ms));
    sv["baseline_regions_median"] = JsonNumber(MedianOf(graph_regions));
  }
  WriteRunFiles(options.out_dir, outcome.report, SeriesCsv(scorer.scales_m(), scorer.frames()));
  outcome.report_path = options.out_dir / "report.json";
  map.SaveRosMap((options.out_dir / "map").string());
  {
    const fs::path log_path = options.out_dir / "navigation.csv";
    std::ofstream os(log_path);
    os << SurveyLogCsv(survey_log);
    if (!os) throw std::runtime_error(log_path.string() + ": write failed");
  }
  if (nav.survey_details) {
    const fs::path path = options.out_dir / "regions.csv";
    std::ofstream os(path);
    os << region_log;
    if (!os) throw std::runtime_error(path.string() + ": write failed");
  }
  if (options.figures) {
    WriteFigures(options.out_dir / "figures", figure, trajectory, map, world, traversable);
    outcome.figures_note = "written to " + (options.out_dir / "figures").string();
  } else {
    outcome.figures_note = "not requested";
  }
  if (options.summary) {
    std::fprintf(options.summary,
                 "roughscan run (navigation): %s, seed %llu: followed %.2f m (driven %.2f m), "
                 "on path %.1f %%, cross-track %.3f m mean, %d surveys\n"
                 "  traversable pixel accuracy: CSC %.3f (recall: traversable %.3f, "
                 "untraversable %.3f), graph baseline %.3f (%.3f, %.3f)\n"
                 "  survey step %.1f ms median (CSC %.1f ms, baseline %.1f ms)\n"
                 "  report: %s\n",
                 scenario.name.c_str(), static_cast<unsigned long long>(scenario.seed), followed_m,
                 driven_m, 100.0 * (drive_frames ? double(on_path_frames) / drive_frames : 0.0),
                 ct_n ? ct_sum / ct_n : kNaN, surveys, csc_pixels.Accuracy(),
                 csc_pixels.TraversableRecall(), csc_pixels.UntraversableRecall(),
                 graph_pixels.Accuracy(), graph_pixels.TraversableRecall(),
                 graph_pixels.UntraversableRecall(), MedianOf(step_ms), MedianOf(csc_ms),
                 MedianOf(graph_ms), outcome.report_path.string().c_str());
  }
  return outcome;
}

}  // namespace roughscan::app
