// Surface motion between two frames by sum-of-absolute-differences matching of a texture
// patch (the paper, §3.1), coarse to fine: an exhaustive search over the whole range on a
// box-filtered pyramid level, ±1 px refinement on each finer level, and a sub-pixel
// equiangular (V) fit of the SAD minimum along each axis at full resolution:
//   d = (S(-1) - S(+1)) / (2 (max(S(-1), S(+1)) - S(0)))
// which is exact for SAD of a locally linear intensity profile. A patch too small to keep
// texture on a coarser level (under 24 px a side) is searched exhaustively at full
// resolution: the pipeline's 12-cell patch over +-217 x +-55 cells at 1280 x 960, 48 285
// offsets, which the AVX2 kernel (vmpsadbw, sixteen offsets per instruction) sums in
// 0.12 ms where the scalar code takes 2.1 ms (bench/pipeline_benchmark BM_MotionSearch).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace roughscan::core {

struct MotionEstimate {
  double du_px = 0.0;  // the patch seen at (u, v) now was at (u + du, v + dv) before
  double dv_px = 0.0;
  double sad_per_px = 0.0;  // mean absolute difference at the best match (grey levels)
  bool ok = false;          // false when the search could not run (patch off the image)
};

class MotionEstimator {
 public:
  // `patch`: the texture patch in the current frame (image coordinates); `range_u_px`,
  // `range_v_px`: largest |du|, |dv| searched. Candidates whose patch would leave the
  // image are not considered. `vector_kernel`: the exhaustive search's SADs sixteen
  // offsets at a time where the processor has AVX2 (the same sums as the scalar code,
  // which `false` forces; tests compare the two).
  MotionEstimator(cv::Size image_size, cv::Rect patch, int range_u_px, int range_v_px,
                  bool vector_kernel = true);

  // `previous`, `current`: single-channel 8-bit images of `image_size`. No allocation
  // after the first call.
  MotionEstimate Estimate(const cv::Mat& previous, const cv::Mat& current);

  const cv::Rect& patch() const { return patch_; }
  int levels() const { return levels_; }
  bool vector_kernel() const { return vector_kernel_; }  // AVX2 used for the search

 private:
  cv::Size size_;
  cv::Rect patch_;
  int range_u_, range_v_;
  int levels_;  // pyramid levels above full resolution
  // Per level: current patch and previous search region, box-downsampled.
  std::vector<cv::Mat> cur_, prev_;
  std::vector<cv::Mat> prev_storage_;   // prev_[l] is a view of it, padded on the right
  std::vector<cv::Point> prev_origin_;  // search region's top-left at each level
  std::vector<std::uint32_t> costs_;    // the coarsest level's SAD at every offset
  bool vector_kernel_ = false;
};

}  // namespace roughscan::core
