#include "app/stripe_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "app/figure_frame.hpp"

namespace roughscan::app {

namespace {

const cv::Scalar kHigh(0, 200, 0), kMid(0, 220, 255), kLow(0, 0, 230), kTruth(255, 255, 0);

// The dot colour of a row's confidence.
cv::Scalar ConfidenceColour(float confidence) {
  return confidence >= 0.8f ? kHigh : confidence >= 0.5f ? kMid : kLow;
}

}  // namespace

void StripeFrameObserver::OnFrame(const core::Frame& frame, const core::FrameResult* result,
                                  const core::FrameTiming&) {
  if (done_ || !result || !result->has_measurement) return;
  // Keep every measured frame until the one at or after the target is kept.
  frame.bgr.copyTo(bgr_);
  profiles_ = result->profiles;
  frame_index_ = frame.index;
  true_col_px_.clear();
  if (truth_)
    for (const sim::StripeTruth& s : truth_->truth().stripes) true_col_px_.push_back(s.col_px);
  kept_ = true;
  done_ = frame.index >= target_;
}

void StripeFrameObserver::AddToReport(Json& report) const {
  if (!kept_) return;
  // The kept frame's rows with a stripe column and their mean confidence.
  int found = 0;
  double confidence_sum = 0.0;
  for (const core::Profile& p : profiles_)
    for (std::size_t i = 0; i < p.row.size(); ++i)
      if (std::isfinite(p.col_px[i]))
        ++found, confidence_sum += i < p.confidence.size() ? p.confidence[i] : 0.0f;
  Json& j = report["stripe_frame"];
  j["frame"] = frame_index_;
  j["rows_found"] = found;
  j["mean_confidence"] = found > 0 ? Json(confidence_sum / found) : Json(nullptr);
}

void StripeFrameObserver::WriteFigure(const std::filesystem::path& out_dir, bool write) const {
  const std::filesystem::path path = out_dir / kStripeFrameFile;
  std::error_code ec;
  if (!write || !kept_) {
    std::filesystem::remove(path, ec);  // no stale frame of an earlier run in this folder
    return;
  }
  // The stripes drawn on a copy enlarged to at least 640 px wide (nearest neighbour, so
  // pixels stay pixels): the true column (cyan tick, left), the found one (dot).
  const int zoom = std::max(1, 640 / std::max(1, bgr_.cols));
  cv::Mat image;
  cv::resize(bgr_, image, {}, zoom, zoom, cv::INTER_NEAREST);
  const auto at = [zoom](double col_px, int row) {
    return cv::Point(static_cast<int>(std::lround((col_px + 0.5) * zoom - 0.5)),
                     row * zoom + zoom / 2);
  };
  for (std::size_t s = 0; s < profiles_.size(); ++s) {
    const core::Profile& p = profiles_[s];
    for (std::size_t i = 0; i < p.row.size(); ++i) {
      const int row = p.row[i];
      if (s < true_col_px_.size() && row >= 0 &&
          static_cast<std::size_t>(row) < true_col_px_[s].size() &&
          std::isfinite(true_col_px_[s][row])) {
        const cv::Point p_true = at(true_col_px_[s][row], row);
        cv::line(image, p_true - cv::Point(4 * zoom + 3, 0), p_true - cv::Point(2 * zoom + 2, 0),
                 kTruth, 1);
      }
      if (!std::isfinite(p.col_px[i])) continue;
      const float c = i < p.confidence.size() ? p.confidence[i] : 0.0f;
      cv::circle(image, at(p.col_px[i], row), std::max(1, zoom / 2), ConfidenceColour(c),
                 cv::FILLED);
    }
  }
  std::vector<LegendEntry> legend{
      {kHigh, "confidence >= 0.8"}, {kMid, "0.5 - 0.8"}, {kLow, "< 0.5"}};
  if (!true_col_px_.empty()) legend.push_back({kTruth, "true stripe (tick)"});
  const cv::Mat figure = FramedFigure(
      image, "Frame " + std::to_string(frame_index_) + ": detected stripe and its confidence",
      legend);
  // Encoded in memory, then written atomically like the run's other files.
  WritePngFile(path, figure);
}

}  // namespace roughscan::app
