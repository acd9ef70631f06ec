#include "core/survey/snn_filter.hpp"

#include <array>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace roughscan::core {

namespace {

// Offsets of one group of symmetric pixels (2 or 4 members).
struct Group {
  std::array<cv::Point, 4> offset;
  int size = 0;
};

// Enumerates the groups of the window once: each offset d != 0 of the window belongs to
// exactly one group; a group is keyed by its canonical member.
std::vector<Group> MakeGroups(int r, SnnVariant variant) {
  std::vector<Group> groups;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx == 0 && dy == 0) continue;
      Group g;
      if (variant == SnnVariant::kPairwise) {
        // Canonical: the member with (dy > 0) or (dy == 0 and dx > 0).
        if (!(dy > 0 || (dy == 0 && dx > 0))) continue;
        g.offset[0] = {dx, dy};
        g.offset[1] = {-dx, -dy};
        g.size = 2;
      } else {
        // Quarter turns of (dx, dy); canonical member in the quadrant dx > 0, dy >= 0.
        if (!(dx > 0 && dy >= 0)) continue;
        g.offset[0] = {dx, dy};
        g.offset[1] = {-dy, dx};
        g.offset[2] = {-dx, -dy};
        g.offset[3] = {dy, -dx};
        g.size = 4;
      }
      groups.push_back(g);
    }
  }
  return groups;
}

// One pass over padded channel planes (each CV_8UC1 with r pixels of border), for C
// channels and groups of G members. One fused loop per row and group that the compiler
// vectorises: the L1 distance of every member to the centre picks the member whose
// channels are added to the running sums (ties keep the earlier member).
template <int C, int G>
void FilterPass(const std::vector<cv::Mat>& planes, int r, const std::vector<Group>& groups,
                bool include_centre, std::vector<cv::Mat>& out_planes) {
  const int rows = out_planes[0].rows;
  const int cols = out_planes[0].cols;
  const int count = static_cast<int>(groups.size()) + (include_centre ? 1 : 0);
  std::vector<std::uint16_t> sum_storage(static_cast<std::size_t>(C) * cols);
  std::uint16_t* sum[C];
  for (int ch = 0; ch < C; ++ch) sum[ch] = sum_storage.data() + static_cast<std::size_t>(ch) * cols;
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* centre[C];
    for (int ch = 0; ch < C; ++ch) centre[ch] = planes[ch].ptr<std::uint8_t>(y + r) + r;
    for (int ch = 0; ch < C; ++ch)
      for (int x = 0; x < cols; ++x) sum[ch][x] = include_centre ? centre[ch][x] : 0;
    for (const Group& g : groups) {
      const std::uint8_t* member[G][C];
      for (int m = 0; m < G; ++m)
        for (int ch = 0; ch < C; ++ch)
          member[m][ch] = planes[ch].ptr<std::uint8_t>(y + r + g.offset[m].y) + r + g.offset[m].x;
      for (int x = 0; x < cols; ++x) {
        int best_d = 0;
        int best[C];
        for (int ch = 0; ch < C; ++ch) {
          const int diff = int(member[0][ch][x]) - int(centre[ch][x]);
          best_d += diff < 0 ? -diff : diff;
          best[ch] = member[0][ch][x];
        }
        for (int m = 1; m < G; ++m) {
          int d = 0;
          for (int ch = 0; ch < C; ++ch) {
            const int diff = int(member[m][ch][x]) - int(centre[ch][x]);
            d += diff < 0 ? -diff : diff;
          }
          const bool take = d < best_d;
          best_d = take ? d : best_d;
          for (int ch = 0; ch < C; ++ch) best[ch] = take ? int(member[m][ch][x]) : best[ch];
        }
        for (int ch = 0; ch < C; ++ch)
          sum[ch][x] = static_cast<std::uint16_t>(sum[ch][x] + best[ch]);
      }
    }
    // Mean of the kept members, rounded.
    const float inv_count = 1.0f / static_cast<float>(count);
    for (int ch = 0; ch < C; ++ch) {
      std::uint8_t* o = out_planes[ch].ptr<std::uint8_t>(y);
      for (int x = 0; x < cols; ++x)
        o[x] = static_cast<std::uint8_t>(static_cast<float>(sum[ch][x]) * inv_count + 0.5f);
    }
  }
}

}  // namespace

void SnnFilter(const cv::Mat& in, cv::Mat& out, const SnnOptions& options) {
  if (in.type() != CV_8UC3 && in.type() != CV_8UC1)
    throw std::invalid_argument("SnnFilter: image must be CV_8UC3 or CV_8UC1, got type " +
                                std::to_string(in.type()));
  if (options.radius_px < 1 || options.radius_px > 7)
    throw std::invalid_argument("SnnFilter: radius_px must be in [1, 7], got " +
                                std::to_string(options.radius_px));
  if (options.iterations < 1)
    throw std::invalid_argument("SnnFilter: iterations must be >= 1, got " +
                                std::to_string(options.iterations));
  if (in.data == out.data && !in.empty())
    throw std::invalid_argument("SnnFilter: output must not alias the input");

  const int r = options.radius_px;
  const std::vector<Group> groups = MakeGroups(r, options.variant);
  std::vector<cv::Mat> planes, padded(in.channels()), out_planes(in.channels());
  cv::split(in, planes);
  for (auto& p : out_planes) p.create(in.size(), CV_8UC1);
  for (int it = 0; it < options.iterations; ++it) {
    for (int ch = 0; ch < in.channels(); ++ch)
      cv::copyMakeBorder(it == 0 ? planes[ch] : out_planes[ch], padded[ch], r, r, r, r,
                         cv::BORDER_REPLICATE);
    const bool pairs = options.variant == SnnVariant::kPairwise;
    if (in.channels() == 3) {
      (pairs ? FilterPass<3, 2> : FilterPass<3, 4>)(padded, r, groups, options.include_centre,
                                                    out_planes);
    } else {
      (pairs ? FilterPass<1, 2> : FilterPass<1, 4>)(padded, r, groups, options.include_centre,
                                                    out_planes);
    }
  }
  cv::merge(out_planes, out);
}

}  // namespace roughscan::core
