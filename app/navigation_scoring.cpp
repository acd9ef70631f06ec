#include "app/navigation_scoring.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "app/figure_frame.hpp"
#include "core/base/math.hpp"
#include "core/base/surface_class.hpp"

namespace roughscan::app {

namespace {

namespace fs = std::filesystem;
using core::kNaN;  // core/base/math.hpp
constexpr double kDegPerRad = core::kRadToDeg;
// The mosaic figure draws the trajectory from this far ahead of the survey pose, and only
// points that project within kFigureClipPx of the image (far off-image points, from ground
// near the horizon, would wrap the polyline).
constexpr double kFigureMinAheadM = 0.05;
constexpr double kFigureClipPx = 1000.0;
// Top view: image pixels per map cell.
constexpr int kTopViewScale = 2;

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

double Ratio(std::int64_t a, std::int64_t b) { return b ? static_cast<double>(a) / b : kNaN; }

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

// Region mean colours painted back: the paper's Fig. 5b (black for no segmentation).
cv::Mat PaintRegions(const core::Segmentation& seg, cv::Size size) {
  if (seg.labels.empty()) return cv::Mat(size, CV_8UC3, cv::Scalar::all(0));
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

// Distance of (x, y) from the centre of the nearest traversable band at this x, scanning
// the class map across the travel direction in kStepM steps over +-kSpanM; NaN when
// there is none within the span.
double CrossTrackError(const sim::World& world, double x, double y,
                       const std::set<core::SurfaceClass>& traversable) {
  constexpr double kStepM = 0.01, kSpanM = 3.0;
  double best = kNaN;
  double start = kNaN;
  for (double dy = -kSpanM; dy <= kSpanM + kStepM; dy += kStepM) {
    const bool in = dy <= kSpanM && traversable.count(world.ClassAt(x, y + dy)) > 0;
    if (in && std::isnan(start)) start = dy;
    if (!in && !std::isnan(start)) {
      const double centre = 0.5 * (start + dy - kStepM);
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

}  // namespace

// ---------------------------------------------------------------------------------------
// Pixel scores

void PixelScore::Add(const PixelScore& o) {
  pixels += o.pixels;
  correct += o.correct;
  truly_traversable += o.truly_traversable;
  traversable_found += o.traversable_found;
  untraversable_found += o.untraversable_found;
}
double PixelScore::Accuracy() const { return Ratio(correct, pixels); }
double PixelScore::TraversableRecall() const { return Ratio(traversable_found, truly_traversable); }
double PixelScore::UntraversableRecall() const {
  return Ratio(untraversable_found, pixels - truly_traversable);
}
double PixelScore::TraversableShare() const { return Ratio(truly_traversable, pixels); }

PixelScore ScoreTraversablePixels(const core::Mosaic& mosaic, const core::Segmentation& seg,
                                  const std::vector<core::RegionBelief>& beliefs,
                                  const core::Pose2& pose, double range_m, const sim::World& world,
                                  const std::set<core::SurfaceClass>& traversable) {
  PixelScore s;
  ForEachScoredGroundPixel(
      mosaic, seg, pose, range_m, world, traversable, [&](int label, bool truth) {
        const bool predicted = beliefs[label].traversability > kTraversableBelief;
        ++s.pixels;
        s.correct += truth == predicted;
        s.truly_traversable += truth;
        s.traversable_found += truth && predicted;
        s.untraversable_found += !truth && !predicted;
      });
  return s;
}

std::set<core::SurfaceClass> TraversableClasses(const core::NavigationConfig& config) {
  std::set<core::SurfaceClass> traversable;
  for (const std::string& name : config.traversable_classes)
    traversable.insert(core::ParseSurfaceClass(name).value_or(core::SurfaceClass::kUnknown));
  return traversable;
}

// ---------------------------------------------------------------------------------------
// PathScorer

double PathScorer::PathEndX(const Scenario& scenario) {
  const core::NavigationConfig& nav = scenario.navigation;
  return scenario.terrain.size_m[0] - nav.lookahead_m - 0.5 * nav.patch_depth_m;
}

PathScorer::PathScorer(const Scenario& scenario, core::FrameLoop& loop,
                       const core::Platform& platform, const sim::Simulator* simulator,
                       const sim::World* world)
    : loop_(loop),
      platform_(platform),
      simulator_(simulator),
      world_(world),
      traversable_(TraversableClasses(scenario.navigation)),
      end_x_m_(PathEndX(scenario)),
      half_size_y_m_(0.5 * scenario.terrain.size_m[1]) {}

void PathScorer::OnFrame(const core::Frame& /*frame*/, const core::FrameResult* result,
                         const core::FrameTiming& /*timing*/) {
  if (!result) return;  // turning or surveying: not a drive frame
  const core::Pose2 pose =
      simulator_ ? simulator_->truth().pose : platform_.Odometry().value_or(core::Pose2{});
  // Distance, path and cross-track scores from the step since the previous drive frame.
  if (have_previous_) {
    const double step = std::hypot(pose.x_m - previous_.x_m, pose.y_m - previous_.y_m);
    driven_m_ += step;
    const bool on = !world_ || traversable_.count(world_->ClassAt(pose.x_m, pose.y_m)) > 0;
    ++drive_frames_;
    on_path_frames_ += on;
    if (!on) left_path_ = true;
    if (pose.x_m < max_x_m_ - kTurnBackMarginM) turned_back_ = true;
    if (!left_path_ && !turned_back_) followed_m_ += step;
    off_path_run_m_ = on ? 0.0 : off_path_run_m_ + step;
    if (world_)
      cross_track_m_.push_back(CrossTrackError(*world_, pose.x_m, pose.y_m, traversable_));
  }
  previous_ = pose;
  have_previous_ = true;
  trajectory_.emplace_back(pose.x_m, pose.y_m);
  max_x_m_ = std::max(max_x_m_, pose.x_m);
  if (pose.x_m > end_x_m_ && !left_path_) reached_end_ = true;
  // The truth-based stop rules.
  if (!stop_rule_.empty()) return;
  if (reached_end_)
    stop_rule_ = "path_end";
  else if (turned_back_)
    stop_rule_ = "turned_back";
  else if (off_path_run_m_ > kOffPathLimitM)
    stop_rule_ = "off_path";
  else if (std::abs(pose.y_m) > half_size_y_m_ - kSideEdgeMarginM || pose.x_m < kStartEdgeXM)
    stop_rule_ = "left_terrain";
  if (!stop_rule_.empty()) loop_.Stop();
}

double PathScorer::on_path_fraction() const { return Ratio(on_path_frames_, drive_frames_); }

double PathScorer::cross_track_mean_m() const {
  double sum = 0;
  int n = 0;
  for (double e : cross_track_m_)
    if (std::isfinite(e)) {
      sum += e;
      ++n;
    }
  return n ? sum / n : kNaN;
}

double PathScorer::cross_track_max_m() const {
  double max = kNaN;
  for (double e : cross_track_m_)
    if (std::isfinite(e) && !(e <= max)) max = e;
  return max;
}

// ---------------------------------------------------------------------------------------
// GraphBaseline

GraphBaseline::GraphBaseline(const core::NavigationConfig& config, bool drives,
                             const sim::World* world)
    : config_(config),
      drives_(drives),
      world_(world),
      traversable_(TraversableClasses(config)),
      labeller_(core::RegionLabellerOptionsFrom(config)) {}

void GraphBaseline::Segment(const cv::Mat& bgr, core::Segmentation& out) {
  // Made on first use: a run that never segments with the baseline does not load the
  // module that holds it (io/media.hpp).
  if (!graph_)
    graph_ = io::media().NewGraphSegmentation(config_.segmentation.graph_sigma,
                                              config_.segmentation.graph_k,
                                              config_.segmentation.graph_min_size);
  graph_->processImage(bgr, labels_);
  SegmentationFromLabels(bgr, labels_, out);
}

void GraphBaseline::OnSurvey(const core::SurveyRecord& record) {
  const core::SurveyProcessor& p = record.processed;
  if (drives_) {
    // The behaviour segmented with this baseline: score its regions and beliefs.
    last_seg_ = &p.segmentation();
    last_beliefs_ = &p.beliefs();
    segment_ms_.push_back(p.segment_ms());
  } else {
    // Beside the CSC: the same smoothed mosaic, labelled by this baseline's own memory.
    const auto start = std::chrono::steady_clock::now();
    Segment(p.smooth(), seg_);
    segment_ms_.push_back(MsSince(start));
    beliefs_ = labeller_.Label(seg_, p.measured_rect(), record.measured_std_m,
                               core::SurfaceClass::kUnknown);
  }
  regions_.push_back(static_cast<double>(last_seg_->regions.size()));
  if (world_)
    pixels_.Add(ScoreTraversablePixels(p.mosaic(), *last_seg_, *last_beliefs_, record.pose,
                                       config_.map_range_m, *world_, traversable_));
}

void GraphBaseline::OnGroundMeasured(const core::GroundMeasurement& m) {
  // The behaviour's memory learns when the baseline drives; otherwise feed this one.
  if (!drives_ && m.has_colour)
    labeller_.Remember(m.colour_bgr, m.std_m, core::SurfaceClass::kUnknown);
}

// ---------------------------------------------------------------------------------------
// SurveyScorer

SurveyScorer::SurveyScorer(const core::NavigationConfig& config,
                           const core::NavigationBehaviour& behaviour, const PathScorer& path,
                           const GraphBaseline* baseline, const sim::World* world, bool figures,
                           std::filesystem::path figures_dir)
    : config_(config),
      behaviour_(behaviour),
      path_(path),
      baseline_(baseline),
      world_(world),
      traversable_(TraversableClasses(config)),
      figures_(figures),
      figures_dir_(std::move(figures_dir)),
      region_log_(
          "survey,region,pixels,ground_samples,traversable_fraction,mean_b,mean_g,mean_r,"
          "similarity,traversability,memory_index,measured\n") {}

void SurveyScorer::OnSurvey(const core::SurveyRecord& record) {
  const core::SurveyProcessor& p = record.processed;
  const core::Segmentation& seg = p.segmentation();
  const std::vector<core::RegionBelief>& beliefs = p.beliefs();
  const bool csc_drives = config_.segmentation.segmenter == core::Segmenter::kCsc;
  // What the survey saw and what the navigator decided.
  SurveyLogRow log;
  log.survey = record.survey;
  log.frame = record.frame;
  log.pose = record.pose;
  log.true_class =
      world_
          ? std::string(core::SurfaceClassName(world_->ClassAt(record.pose.x_m, record.pose.y_m)))
          : "";
  log.measured_std_m = record.measured_std_m;
  if (const int r = core::RegionLabeller::RegionInRect(seg, p.measured_rect()); r >= 0)
    log.bottom_traversability = beliefs[r].traversability;
  log.regions = static_cast<int>(seg.regions.size());
  log.memory_entries = static_cast<int>(behaviour_.labeller().memory().size());
  const core::Navigator& navigator = behaviour_.navigator();
  for (const core::PatchScore& s : navigator.ScoreHeadings(behaviour_.map(), record.pose)) {
    if (s.known_fraction >= navigator.options().min_known_fraction &&
        (std::isnan(log.best_score) || s.score > log.best_score))
      log.best_score = s.score;
    log.qualifying += s.qualifies;
  }
  log.drive = record.decision.kind == core::NavigationDecision::Kind::kDrive;
  log.heading_change_rad = record.decision.heading_change_rad;
  if (log.drive) log.patch_score = record.decision.patch_score;
  step_ms_.push_back(record.step_ms);
  mosaic_size_ = p.mosaic().bgr.size();
  // The CSC's labels against the true classes.
  if (csc_drives) {
    csc_ms_.push_back(p.segment_ms());
    csc_regions_.push_back(static_cast<double>(seg.regions.size()));
    if (world_) {
      const PixelScore s = ScoreTraversablePixels(p.mosaic(), seg, beliefs, record.pose,
                                                  config_.map_range_m, *world_, traversable_);
      csc_pixels_.Add(s);
      if (s.pixels) log.pixel_accuracy = static_cast<double>(s.correct) / s.pixels;
    }
  }
  rows_.push_back(log);
  if (config_.survey_details && world_ && csc_drives) LogRegions(record);
  if (config_.survey_details && figures_) WriteSurveyFigure(record);
  KeepFigure(record);
}

void SurveyScorer::LogRegions(const core::SurveyRecord& record) {
  // One row per region with ground pixels: what the labeller believed, against truth.
  const core::SurveyProcessor& p = record.processed;
  const core::Segmentation& seg = p.segmentation();
  const std::vector<core::RegionBelief>& beliefs = p.beliefs();
  std::vector<int> ground, truly;
  RegionTruth(p.mosaic(), seg, record.pose, config_.map_range_m, *world_, traversable_, ground,
              truly);
  for (std::size_t r = 0; r < seg.regions.size(); ++r) {
    if (ground[r] == 0) continue;
    const cv::Vec3d c = seg.regions[r].mean_bgr;
    char line[256];
    std::snprintf(line, sizeof line, "%d,%zu,%d,%d,%.4f,%.1f,%.1f,%.1f,%.4f,%.4f,%d,%d\n",
                  record.survey, r, seg.regions[r].pixels, ground[r],
                  static_cast<double>(truly[r]) / ground[r], c[0], c[1], c[2],
                  beliefs[r].similarity, beliefs[r].traversability, beliefs[r].memory_index,
                  beliefs[r].measured ? 1 : 0);
    region_log_ += line;
  }
}

void SurveyScorer::WriteSurveyFigure(const core::SurveyRecord& record) const {
  // Mosaic | CSC regions | baseline regions, the measured rectangle in yellow.
  const core::SurveyProcessor& p = record.processed;
  const cv::Size size = p.mosaic().bgr.size();
  const bool csc_drives = config_.segmentation.segmenter == core::Segmenter::kCsc;
  const cv::Mat csc_img = PaintRegions(csc_drives ? p.segmentation() : core::Segmentation{}, size);
  const cv::Mat graph_img =
      PaintRegions(baseline_ ? baseline_->segmentation() : core::Segmentation{}, size);
  cv::Mat row;
  cv::hconcat(std::vector<cv::Mat>{p.mosaic().bgr, csc_img, graph_img}, row);
  cv::rectangle(row, p.measured_rect(), cv::Scalar(0, 255, 255), 2);
  char name[32];
  std::snprintf(name, sizeof name, "survey_%03d.png", record.survey);
  fs::create_directories(figures_dir_);
  WritePngFile((figures_dir_ / name).string(), row);
}

void SurveyScorer::KeepFigure(const core::SurveyRecord& record) {
  // The first survey, replaced once by the first that led to a drive.
  const bool drives_now = record.decision.kind == core::NavigationDecision::Kind::kDrive;
  if (figure_.taken && (figure_.drove || !drives_now)) return;
  const core::SurveyProcessor& p = record.processed;
  const bool csc_drives = config_.segmentation.segmenter == core::Segmenter::kCsc;
  figure_.taken = true;
  figure_.drove = drives_now;
  figure_.trajectory_from = path_.trajectory().size();
  figure_.patch_polygon.clear();
  figure_.mosaic = p.mosaic();
  figure_.mosaic.bgr = p.mosaic().bgr.clone();
  figure_.mosaic.valid = p.mosaic().valid.clone();
  figure_.csc = csc_drives ? p.segmentation() : core::Segmentation{};
  figure_.csc.labels = figure_.csc.labels.clone();
  figure_.graph = baseline_ ? baseline_->segmentation() : core::Segmentation{};
  figure_.graph.labels = figure_.graph.labels.clone();
  figure_.bottom_rect = p.measured_rect();
  figure_.pose = record.pose;
  if (drives_now) {
    for (const Eigen::Vector2d& c :
         behaviour_.navigator().PatchCorners(record.decision.heading_change_rad)) {
      cv::Point2d px;
      if (p.mosaic().PixelOf({c.x(), c.y(), 0}, px))
        figure_.patch_polygon.emplace_back(cvRound(px.x), cvRound(px.y));
    }
  }
}

std::string SurveyScorer::NavigationCsv() const {
  std::ostringstream os;
  os << "survey,frame,x_m,y_m,heading_deg,true_class,measured_std_m,bottom_traversability,"
        "regions,memory_entries,best_patch_score,qualifying_headings,decision,"
        "heading_change_deg,patch_score,traversable_pixel_accuracy\n";
  const auto num = [&](double v) {
    if (std::isfinite(v)) os << v;
    os << ',';
  };
  for (const SurveyLogRow& r : rows_) {
    os << r.survey << ',' << r.frame << ',';
    num(r.pose.x_m);
    num(r.pose.y_m);
    num(r.pose.heading_rad * kDegPerRad);
    os << r.true_class << ',';
    num(r.measured_std_m);
    num(r.bottom_traversability);
    os << r.regions << ',' << r.memory_entries << ',';
    num(r.best_score);
    os << r.qualifying << ',' << (r.drive ? "drive" : "rotate") << ',';
    num(r.heading_change_rad * kDegPerRad);
    num(r.patch_score);
    if (std::isfinite(r.pixel_accuracy)) os << r.pixel_accuracy;
    os << '\n';
  }
  return os.str();
}

// ---------------------------------------------------------------------------------------
// Figures

void WriteNavigationFigures(const fs::path& dir, const FigureSurvey& fig,
                            const std::vector<Eigen::Vector2d>& trajectory,
                            const core::TraversabilityMap& map, const sim::World* world) {
  fs::create_directories(dir);
  if (fig.taken) {
    // (a) Mosaic with the trajectory that followed, projected from the survey pose.
    cv::Mat mosaic = fig.mosaic.bgr.clone();
    std::vector<cv::Point> line;
    for (std::size_t i = fig.trajectory_from; i < trajectory.size(); ++i) {
      const Eigen::Vector2d r = core::RobotFromWorld(fig.pose, trajectory[i]);
      cv::Point2d px;
      if (r.x() <= kFigureMinAheadM || !fig.mosaic.PixelOf({r.x(), r.y(), 0}, px)) continue;
      if (px.x < -kFigureClipPx || px.y < -kFigureClipPx ||
          px.x > fig.mosaic.bgr.cols + kFigureClipPx || px.y > fig.mosaic.bgr.rows + kFigureClipPx)
        continue;
      line.emplace_back(cvRound(px.x), cvRound(px.y));
    }
    if (line.size() > 1) cv::polylines(mosaic, line, false, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    WritePngFile((dir / "navigation_mosaic.png").string(),
                FramedFigure(mosaic, "Survey mosaic (laser off) and the path driven after it",
                             {{cv::Scalar(0, 0, 255), "trajectory after the survey"}}));
    // (b) Segmentations with region mean colours, the measured (bottom) rectangle and the
    // chosen patch (top); CSC left, the graph baseline right.
    cv::Mat csc = PaintRegions(fig.csc, fig.mosaic.bgr.size());
    cv::Mat graph = PaintRegions(fig.graph, fig.mosaic.bgr.size());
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
    WritePngFile((dir / "navigation_segmentation.png").string(),
                FramedFigure(both, "Segmentation of the mosaic: CSC (left), graph baseline (right)",
                             {{cv::Scalar(0, 255, 255), "measured rectangle"},
                              {cv::Scalar(255, 255, 0), "chosen patch"}}));
  }
  // (c) Top view: true classes (left) and the traversability map (right), with the
  // trajectory; x to the right, y up, 2 cells per map cell.
  const int scale = kTopViewScale;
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
  // Each panel framed with its title, legend, metre ticks and scale bar, then stacked.
  const TopViewScale metres{map.origin().x(), map.origin().y(), map.resolution_m() / scale};
  const cv::Scalar red(0, 0, 255);
  const auto swatch = [](core::SurfaceClass c) {
    const cv::Vec3b v = ClassColour(c);
    return cv::Scalar(v[0], v[1], v[2]);
  };
  const cv::Mat truth_panel =
      FramedFigure(truth, "True surface classes (simulator) and the trajectory",
                   {{swatch(core::SurfaceClass::kDirt), "dirt"},
                    {swatch(core::SurfaceClass::kGrass), "grass"},
                    {swatch(core::SurfaceClass::kGravel), "gravel"},
                    {swatch(core::SurfaceClass::kSmooth), "smooth"},
                    {swatch(core::SurfaceClass::kMulch), "mulch"},
                    {red, "trajectory"}},
                   metres);
  const cv::Mat map_panel = FramedFigure(occupancy, "Traversability map built by the robot",
                                         {{cv::Scalar::all(255), "traversable"},
                                          {cv::Scalar::all(0), "not traversable"},
                                          {cv::Scalar::all(205), "never seen"},
                                          {red, "trajectory"}},
                                         metres);
  // The panels' legends differ in length: pad both to the wider one (white).
  const int width = std::max(truth_panel.cols, map_panel.cols);
  cv::Mat a, b, top;
  cv::copyMakeBorder(truth_panel, a, 0, 0, 0, width - truth_panel.cols, cv::BORDER_CONSTANT,
                     cv::Scalar::all(255));
  cv::copyMakeBorder(map_panel, b, 0, 0, 0, width - map_panel.cols, cv::BORDER_CONSTANT,
                     cv::Scalar::all(255));
  cv::vconcat(a, b, top);
  WritePngFile((dir / "navigation_topview.png").string(), top);
}

}  // namespace roughscan::app
