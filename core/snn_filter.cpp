#include "core/snn_filter.hpp"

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

// One pass over a padded image with `channels` interleaved 8-bit channels.
template <int kChannels>
void FilterPass(const cv::Mat& padded, int r, const std::vector<Group>& groups, bool include_centre,
                cv::Mat& out) {
  const int rows = out.rows;
  const int cols = out.cols;
  const int count = static_cast<int>(groups.size()) + (include_centre ? 1 : 0);
  const float inv_count = 1.0f / static_cast<float>(count);
  // Byte offsets of every group member relative to the centre in the padded image.
  std::vector<std::array<std::ptrdiff_t, 4>> member_offset(groups.size());
  const std::ptrdiff_t step = static_cast<std::ptrdiff_t>(padded.step[0]);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    for (int m = 0; m < groups[k].size; ++m) {
      member_offset[k][m] = groups[k].offset[m].y * step + groups[k].offset[m].x * kChannels;
    }
  }
  const int group_size = groups.empty() ? 0 : groups[0].size;
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* centre_row = padded.ptr<std::uint8_t>(y + r) + r * kChannels;
    std::uint8_t* out_row = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < cols; ++x) {
      const std::uint8_t* c = centre_row + x * kChannels;
      std::array<int, kChannels> sum{};
      if (include_centre) {
        for (int ch = 0; ch < kChannels; ++ch) sum[ch] = c[ch];
      }
      // In every group keep the member nearest to the centre in L1 colour distance.
      for (std::size_t k = 0; k < member_offset.size(); ++k) {
        const std::uint8_t* best = nullptr;
        int best_d = 1 << 30;
        for (int m = 0; m < group_size; ++m) {
          const std::uint8_t* p = c + member_offset[k][m];
          int d = 0;
          for (int ch = 0; ch < kChannels; ++ch) d += std::abs(int(p[ch]) - int(c[ch]));
          if (d < best_d) {
            best_d = d;
            best = p;
          }
        }
        for (int ch = 0; ch < kChannels; ++ch) sum[ch] += best[ch];
      }
      for (int ch = 0; ch < kChannels; ++ch) {
        out_row[x * kChannels + ch] =
            static_cast<std::uint8_t>(static_cast<float>(sum[ch]) * inv_count + 0.5f);
      }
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
  cv::Mat source = in;
  cv::Mat padded;
  for (int it = 0; it < options.iterations; ++it) {
    cv::copyMakeBorder(source, padded, r, r, r, r, cv::BORDER_REPLICATE);
    out.create(in.size(), in.type());
    if (in.channels() == 3) {
      FilterPass<3>(padded, r, groups, options.include_centre, out);
    } else {
      FilterPass<1>(padded, r, groups, options.include_centre, out);
    }
    if (it + 1 < options.iterations) source = out.clone();
  }
}

}  // namespace roughscan::core
