#include "core/survey/csc_segmenter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace roughscan::core {

namespace {

// Axial directions of the six hexagonal neighbours, in angular order.
constexpr int kDq[6] = {1, 0, -1, -1, 0, 1};
constexpr int kDr[6] = {0, 1, 1, 0, -1, -1};

// The 12 adjacencies inside an island: centre (0) to ring (1..6), ring k to ring k+1.
constexpr int kEdgeA[12] = {0, 0, 0, 0, 0, 0, 1, 2, 3, 4, 5, 6};
constexpr int kEdgeB[12] = {1, 2, 3, 4, 5, 6, 2, 3, 4, 5, 6, 1};
// Direction from sub-island kEdgeA to kEdgeB: centre to ring k is D[k]; ring k to ring
// k + 1 is D[k + 1] - D[k] = D[k + 2].
constexpr int kEdgeDir[12] = {0, 1, 2, 3, 4, 5, 2, 3, 4, 5, 0, 1};

// Parent slot of an element at island position p (0 centre, 1..6 ring): an element in the
// ring of island X at direction k is at direction k + 3 in the neighbour island X + D[k],
// so ring directions 0..2 use slot 0 and 3..5 slot 1; a centre has one parent (slot 0).
constexpr int SlotOfPosition(int p) { return p == 0 ? 0 : ((p - 1) < 3 ? 0 : 1); }

int FloorDiv2(int a) { return a >> 1; }       // floor(a / 2), C++20 arithmetic shift
int CeilDiv2(int a) { return -((-a) >> 1); }  // ceil(a / 2)

// Small union-find over local indices.
struct UnionFind {
  std::vector<int> parent;
  void Reset(int n) {
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0);
  }
  int Find(int a) {
    while (parent[a] != a) {
      parent[a] = parent[parent[a]];
      a = parent[a];
    }
    return a;
  }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// A code element: colour sums (over its pixels, counting overlaps once per sub-element),
// its mean colour in HSV, and its parent code element in each of the (up to) two islands of
// the next level that contain its island.
struct CodeElement {
  float sum_b, sum_g, sum_r, weight;
  std::uint8_t h, s, v;
  std::int32_t parent[2];
  std::int32_t label;
};

// The islands of one level: a dense grid over island coordinates (i, j) with the code
// elements of each island stored contiguously.
struct Level {
  int i0 = 0, j0 = 0, ni = 0, nj = 0;
  std::vector<std::int32_t> first;  // first code element of island (i, j), ni * nj
  std::vector<std::int32_t> count;  // number of code elements (0: empty / outside)
  std::vector<CodeElement> ces;
  int Index(int i, int j) const {
    const int a = i - i0, b = j - j0;
    if (a < 0 || b < 0 || a >= ni || b >= nj) return -1;
    return b * ni + a;
  }
};

// Single-precision BgrToHsvFull for the per-element means (the hot path).
cv::Vec3b BgrToHsvFullF(float b, float g, float r) {
  const float mx = std::max(b, std::max(g, r));
  const float mn = std::min(b, std::min(g, r));
  const float delta = mx - mn;
  float h = 0.0f;
  if (delta > 1e-6f) {
    const float k = 60.0f / delta;
    if (mx == r) {
      h = (g - b) * k;
    } else if (mx == g) {
      h = 120.0f + (b - r) * k;
    } else {
      h = 240.0f + (r - g) * k;
    }
    if (h < 0) h += 360.0f;
  }
  const float s = mx > 1e-6f ? 255.0f * delta / mx : 0.0f;
  const int hi = static_cast<int>(h * (256.0f / 360.0f) + 0.5f) & 255;
  return cv::Vec3b(static_cast<std::uint8_t>(hi),
                   static_cast<std::uint8_t>(std::min(255.0f, s + 0.5f)),
                   static_cast<std::uint8_t>(std::min(255.0f, mx + 0.5f)));
}

void FinishMean(CodeElement& ce) {
  const float inv = 1.0f / ce.weight;
  const cv::Vec3b hsv = BgrToHsvFullF(ce.sum_b * inv, ce.sum_g * inv, ce.sum_r * inv);
  ce.h = hsv[0];
  ce.s = hsv[1];
  ce.v = hsv[2];
  ce.parent[0] = ce.parent[1] = -1;
  ce.label = -1;
}

// Key of an ordered pair of region labels.
std::int64_t Pair(int a, int b) {
  return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

double Dist2(const cv::Vec3f& a, const cv::Vec3f& b) {
  const cv::Vec3f d = a - b;
  return double(d[0]) * d[0] + double(d[1]) * d[1] + double(d[2]) * d[2];
}

}  // namespace

void CscOptions::Validate() const {
  const auto need = [](bool ok, const char* field, double value) {
    if (!ok)
      throw std::invalid_argument(std::string("CscOptions.") + field + " out of range, got " +
                                  std::to_string(value));
  };
  need(value_rel_tol >= 0 && value_rel_tol <= 1, "value_rel_tol", value_rel_tol);
  need(value_abs_tol >= 0 && value_abs_tol <= 255, "value_abs_tol", value_abs_tol);
  need(saturation_tol >= 0 && saturation_tol <= 255, "saturation_tol", saturation_tol);
  need(dark_saturation_extra >= 0 && dark_saturation_extra <= 255, "dark_saturation_extra",
       dark_saturation_extra);
  need(achromatic_saturation >= 0 && achromatic_saturation <= 255, "achromatic_saturation",
       achromatic_saturation);
  need(achromatic_saturation_dark >= 0 && achromatic_saturation_dark <= 255,
       "achromatic_saturation_dark", achromatic_saturation_dark);
  need(hue_tol >= 0 && hue_tol <= 128, "hue_tol", hue_tol);
  need(hue_tol_low_chroma >= 0 && hue_tol_low_chroma <= 128, "hue_tol_low_chroma",
       hue_tol_low_chroma);
  need(hue_chroma_scale > 0, "hue_chroma_scale", hue_chroma_scale);
  need(link_tolerance_scale > 0 && link_tolerance_scale <= 10, "link_tolerance_scale",
       link_tolerance_scale);
  need(min_region_px >= 0, "min_region_px", min_region_px);
}

cv::Vec3b BgrToHsvFull(double b, double g, double r) {
  // V = max, S = 255 (max - min) / max, H = 256/360 * hue angle (OpenCV HSV_FULL).
  const double mx = std::max({b, g, r});
  const double mn = std::min({b, g, r});
  const double delta = mx - mn;
  double h = 0.0;
  if (delta > 1e-9) {
    if (mx == r) {
      h = 60.0 * (g - b) / delta;
    } else if (mx == g) {
      h = 120.0 + 60.0 * (b - r) / delta;
    } else {
      h = 240.0 + 60.0 * (r - g) / delta;
    }
    if (h < 0) h += 360.0;
  }
  const double s = mx > 1e-9 ? 255.0 * delta / mx : 0.0;
  const int hi = static_cast<int>(std::lround(h * 256.0 / 360.0)) & 255;
  return cv::Vec3b(static_cast<std::uint8_t>(hi),
                   static_cast<std::uint8_t>(std::clamp<long>(std::lround(s), 0, 255)),
                   static_cast<std::uint8_t>(std::clamp<long>(std::lround(mx), 0, 255)));
}

ColourSimilarity::ColourSimilarity(const CscOptions& o, double scale) {
  o.Validate();
  // Tables indexed by the mean value V (and saturation S for the hue tolerance).
  for (int v = 0; v < 256; ++v) {
    const double dark = 1.0 - v / 255.0;
    value_tol_[v] = static_cast<std::int16_t>(
        std::lround(scale * std::max(o.value_abs_tol, o.value_rel_tol * v)));
    saturation_tol_[v] = static_cast<std::int16_t>(
        std::lround(scale * (o.saturation_tol + o.dark_saturation_extra * dark * dark)));
    achromatic_s_[v] = static_cast<std::int16_t>(
        std::lround(o.achromatic_saturation +
                    (o.achromatic_saturation_dark - o.achromatic_saturation) * dark * dark));
  }
  for (int sb = 0; sb < 32; ++sb) {
    for (int vb = 0; vb < 32; ++vb) {
      // Chroma S * V / 255 at the bin centre; hue tolerance widens exponentially as it falls.
      const double chroma = (sb * 8 + 4) * (vb * 8 + 4) / 255.0;
      const double tol =
          o.hue_tol + (o.hue_tol_low_chroma - o.hue_tol) * std::exp(-chroma / o.hue_chroma_scale);
      hue_tol_[sb * 32 + vb] = static_cast<std::int16_t>(std::lround(std::min(128.0, scale * tol)));
    }
  }
}

struct CscSegmenter::Impl {
  CscOptions options;
  ColourSimilarity pixel_similar;
  ColourSimilarity link_similar;
  cv::Mat hsv;
  std::vector<std::int32_t> pixel_ce;  // level-0 code element per pixel and slot (2 per pixel)
  std::vector<Level> levels;
  int level_count = 0;
  int rows = 0, cols = 0, row0 = 0, col0 = 0;
  UnionFind uf;
  std::vector<int> root_to_ce;

  explicit Impl(const CscOptions& o)
      : options(o), pixel_similar(o, 1.0), link_similar(o, o.link_tolerance_scale) {}

  // Axial coordinates <-> pixel index (-1 outside the image).
  int PixelAt(int q, int r) const {
    const int row = r + row0;
    if (row < 0 || row >= rows) return -1;
    const int col = q + FloorDiv2(r) + col0;
    if (col < 0 || col >= cols) return -1;
    return row * cols + col;
  }

  void BuildLevel0(const cv::Mat& bgr);
  void BuildNextLevel(int n);
  // Calls f(parent_in_a, parent_in_b) for each element shared by neighbouring islands
  // a and b of level n (coordinates), whose offset b - a is direction k.
  template <class F>
  void ForEachOverlap(int n, int ai, int aj, int k, F&& f) const;
  void LinkTopAndSplit(const cv::Mat& bgr, Segmentation& out);
  void MergeSmallRegions(const cv::Mat& bgr, Segmentation& out) const;
};

void CscSegmenter::Impl::BuildLevel0(const cv::Mat& bgr) {
  Level& L = levels[0];
  const int rmin = -row0, rmax = rows - 1 - row0;
  const int qmin = -col0 - FloorDiv2(rmax), qmax = cols - 1 - col0 - FloorDiv2(rmin);
  L.i0 = CeilDiv2(qmin - 1);
  L.j0 = CeilDiv2(rmin - 1);
  L.ni = FloorDiv2(qmax + 1) - L.i0 + 1;
  L.nj = FloorDiv2(rmax + 1) - L.j0 + 1;
  L.first.assign(static_cast<std::size_t>(L.ni) * L.nj, 0);
  L.count.assign(static_cast<std::size_t>(L.ni) * L.nj, 0);
  L.ces.clear();
  L.ces.reserve(static_cast<std::size_t>(rows) * cols / 3);
  pixel_ce.assign(static_cast<std::size_t>(rows) * cols * 2, -1);

  const std::uint8_t* hsv_data = hsv.ptr<std::uint8_t>(0);
  const std::uint8_t* bgr_data = bgr.ptr<std::uint8_t>(0);
  // Island centres 2X lie on even rows (row0 is even), where the ring D[k] is at these
  // pixel-index offsets: (1,0) +1, (0,1) +W, (-1,1) +W-1, (-1,0) -1, (0,-1) -W-1, (1,-1) -W.
  const int ring_offset[6] = {1, cols, cols - 1, -1, -cols - 1, -cols};
  int px[7];
  int parent[7];
  int ce_of_root[7];
  for (int j = L.j0; j < L.j0 + L.nj; ++j) {
    const int centre_row = 2 * j + row0;
    if (centre_row < -1 || centre_row > rows) continue;
    // Centre column 2i + j + col0 must be within one pixel of the image.
    const int i_lo = std::max(L.i0, CeilDiv2(-1 - j - col0));
    const int i_hi = std::min(L.i0 + L.ni - 1, FloorDiv2(cols - j - col0));
    const bool rows_inside = centre_row >= 1 && centre_row + 1 < rows;
    for (int i = i_lo; i <= i_hi; ++i) {
      const int centre_col = 2 * i + j + col0;
      const bool inside = rows_inside && centre_col >= 1 && centre_col + 1 < cols;
      // The island's 7 pixels: centre 2X, ring 2X + D[k].
      int valid = 7;
      if (inside) {
        px[0] = centre_row * cols + centre_col;
        for (int k = 0; k < 6; ++k) px[k + 1] = px[0] + ring_offset[k];
      } else {
        valid = 0;
        px[0] = PixelAt(2 * i, 2 * j);
        valid += px[0] >= 0;
        for (int k = 0; k < 6; ++k) {
          px[k + 1] = PixelAt(2 * i + kDq[k], 2 * j + kDr[k]);
          valid += px[k + 1] >= 0;
        }
      }
      const int island = L.Index(i, j);
      L.first[island] = static_cast<std::int32_t>(L.ces.size());
      if (valid == 0) continue;
      // Fast path: an interior island whose centre is similar to its whole ring is one
      // code element (every pixel is connected through the centre).
      if (inside) {
        const std::uint8_t* hc = hsv_data + 3 * px[0];
        bool uniform = true;
        for (int k = 1; k < 7 && uniform; ++k) {
          const std::uint8_t* hk = hsv_data + 3 * px[k];
          uniform = pixel_similar.Similar(hc[0], hc[1], hc[2], hk[0], hk[1], hk[2]);
        }
        if (uniform) {
          CodeElement ce{0, 0, 0, 7.0f, 0, 0, 0, {-1, -1}, -1};
          const int id = static_cast<int>(L.ces.size());
          for (int p = 0; p < 7; ++p) {
            const std::uint8_t* c = bgr_data + 3 * px[p];
            ce.sum_b += c[0];
            ce.sum_g += c[1];
            ce.sum_r += c[2];
            pixel_ce[2 * static_cast<std::size_t>(px[p]) + SlotOfPosition(p)] = id;
          }
          FinishMean(ce);
          L.ces.push_back(ce);
          L.count[island] = 1;
          continue;
        }
      }
      // Connected sets of similar pixels over the 12 hexagonal adjacencies.
      for (int p = 0; p < 7; ++p) parent[p] = p;
      for (int e = 0; e < 12; ++e) {
        const int a = px[kEdgeA[e]], b = px[kEdgeB[e]];
        if (a < 0 || b < 0) continue;
        const std::uint8_t* ha = hsv_data + 3 * a;
        const std::uint8_t* hb = hsv_data + 3 * b;
        if (!pixel_similar.Similar(ha[0], ha[1], ha[2], hb[0], hb[1], hb[2])) continue;
        int ra = kEdgeA[e], rb = kEdgeB[e];
        while (parent[ra] != ra) ra = parent[ra];
        while (parent[rb] != rb) rb = parent[rb];
        if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
      }
      for (int p = 0; p < 7; ++p) ce_of_root[p] = -1;
      for (int p = 0; p < 7; ++p) {
        if (px[p] < 0) continue;
        int root = p;
        while (parent[root] != root) root = parent[root];
        if (ce_of_root[root] < 0) {
          ce_of_root[root] = static_cast<int>(L.ces.size());
          L.ces.push_back(CodeElement{0, 0, 0, 0, 0, 0, 0, {-1, -1}, -1});
        }
        CodeElement& ce = L.ces[ce_of_root[root]];
        const std::uint8_t* c = bgr_data + 3 * px[p];
        ce.sum_b += c[0];
        ce.sum_g += c[1];
        ce.sum_r += c[2];
        ce.weight += 1.0f;
        pixel_ce[2 * static_cast<std::size_t>(px[p]) + SlotOfPosition(p)] = ce_of_root[root];
      }
      L.count[island] = static_cast<std::int32_t>(L.ces.size()) - L.first[island];
      for (int c = L.first[island]; c < static_cast<int>(L.ces.size()); ++c) FinishMean(L.ces[c]);
    }
  }
}

template <class F>
void CscSegmenter::Impl::ForEachOverlap(int n, int ai, int aj, int k, F&& f) const {
  // The shared element is A + B one level down (a pixel when n == 0). It sits at ring
  // direction k of A (slot SlotOfPosition(k + 1)) and k + 3 of B (the other slot).
  const int mi = 2 * ai + kDq[k], mj = 2 * aj + kDr[k];
  const int slot_a = SlotOfPosition(k + 1), slot_b = 1 - slot_a;
  if (n == 0) {
    const int p = PixelAt(mi, mj);
    if (p < 0) return;
    const int pa = pixel_ce[2 * static_cast<std::size_t>(p) + slot_a];
    const int pb = pixel_ce[2 * static_cast<std::size_t>(p) + slot_b];
    if (pa >= 0 && pb >= 0) f(pa, pb);
    return;
  }
  const Level& M = levels[n - 1];
  const int m = M.Index(mi, mj);
  if (m < 0 || M.count[m] == 0) return;
  for (int c = M.first[m]; c < M.first[m] + M.count[m]; ++c) {
    const int pa = M.ces[c].parent[slot_a];
    const int pb = M.ces[c].parent[slot_b];
    if (pa >= 0 && pb >= 0) f(pa, pb);
  }
}

void CscSegmenter::Impl::BuildNextLevel(int n) {
  Level& L = levels[n];
  Level& U = levels[n + 1];
  U.i0 = CeilDiv2(L.i0 - 1);
  U.j0 = CeilDiv2(L.j0 - 1);
  U.ni = FloorDiv2(L.i0 + L.ni - 1 + 1) - U.i0 + 1;
  U.nj = FloorDiv2(L.j0 + L.nj - 1 + 1) - U.j0 + 1;
  U.first.assign(static_cast<std::size_t>(U.ni) * U.nj, 0);
  U.count.assign(static_cast<std::size_t>(U.ni) * U.nj, 0);
  U.ces.clear();

  int sub_index[7], sub_i[7], sub_j[7], base[7];
  for (int J = U.j0; J < U.j0 + U.nj; ++J) {
    for (int I = U.i0; I < U.i0 + U.ni; ++I) {
      const int island = U.Index(I, J);
      U.first[island] = static_cast<std::int32_t>(U.ces.size());
      // Sub-islands 2X (position 0) and 2X + D[k] (position k + 1).
      int total = 0;
      for (int p = 0; p < 7; ++p) {
        sub_i[p] = 2 * I + (p ? kDq[p - 1] : 0);
        sub_j[p] = 2 * J + (p ? kDr[p - 1] : 0);
        const int s = L.Index(sub_i[p], sub_j[p]);
        sub_index[p] = (s >= 0 && L.count[s] > 0) ? s : -1;
        base[p] = total;
        if (sub_index[p] >= 0) total += L.count[s];
      }
      if (total == 0) continue;
      // Fast path: every sub-island is one code element and the centre one links to each
      // ring one through their overlap: the island is one code element.
      if (total == 7 && sub_index[0] >= 0) {
        bool all_linked = true;
        const CodeElement& centre = L.ces[L.first[sub_index[0]]];
        for (int p = 1; p < 7 && all_linked; ++p) {
          if (sub_index[p] < 0) {
            all_linked = false;
            break;
          }
          bool overlaps = false;
          ForEachOverlap(n, sub_i[0], sub_j[0], p - 1, [&](int, int) { overlaps = true; });
          const CodeElement& ring = L.ces[L.first[sub_index[p]]];
          all_linked = overlaps &&
                       link_similar.Similar(centre.h, centre.s, centre.v, ring.h, ring.s, ring.v);
        }
        if (all_linked) {
          const int id = static_cast<int>(U.ces.size());
          CodeElement ce{0, 0, 0, 0, 0, 0, 0, {-1, -1}, -1};
          for (int p = 0; p < 7; ++p) {
            CodeElement& child = L.ces[L.first[sub_index[p]]];
            ce.sum_b += child.sum_b;
            ce.sum_g += child.sum_g;
            ce.sum_r += child.sum_r;
            ce.weight += child.weight;
            child.parent[SlotOfPosition(p)] = id;
          }
          FinishMean(ce);
          U.ces.push_back(ce);
          U.count[island] = 1;
          continue;
        }
      }
      uf.Reset(total);
      // Link overlapping, similar code elements across each of the 12 adjacencies.
      for (int e = 0; e < 12; ++e) {
        const int a = kEdgeA[e], b = kEdgeB[e];
        if (sub_index[a] < 0 || sub_index[b] < 0) continue;
        const int k = kEdgeDir[e];
        const int first_a = L.first[sub_index[a]], first_b = L.first[sub_index[b]];
        ForEachOverlap(n, sub_i[a], sub_j[a], k, [&](int pa, int pb) {
          const int la = base[a] + (pa - first_a), lb = base[b] + (pb - first_b);
          if (uf.Find(la) == uf.Find(lb)) return;
          const CodeElement& ca = L.ces[pa];
          const CodeElement& cb = L.ces[pb];
          if (link_similar.Similar(ca.h, ca.s, ca.v, cb.h, cb.s, cb.v)) uf.Union(la, lb);
        });
      }
      // Each linked set becomes one code element of level n+1.
      root_to_ce.assign(total, -1);
      for (int p = 0; p < 7; ++p) {
        if (sub_index[p] < 0) continue;
        const int slot = SlotOfPosition(p);
        const int first = L.first[sub_index[p]];
        for (int c = 0; c < L.count[sub_index[p]]; ++c) {
          const int root = uf.Find(base[p] + c);
          if (root_to_ce[root] < 0) {
            root_to_ce[root] = static_cast<int>(U.ces.size());
            U.ces.push_back(CodeElement{0, 0, 0, 0, 0, 0, 0, {-1, -1}, -1});
          }
          CodeElement& child = L.ces[first + c];
          CodeElement& ce = U.ces[root_to_ce[root]];
          ce.sum_b += child.sum_b;
          ce.sum_g += child.sum_g;
          ce.sum_r += child.sum_r;
          ce.weight += child.weight;
          child.parent[slot] = root_to_ce[root];
        }
      }
      U.count[island] = static_cast<std::int32_t>(U.ces.size()) - U.first[island];
      for (int c = U.first[island]; c < static_cast<int>(U.ces.size()); ++c) FinishMean(U.ces[c]);
    }
  }
}

void CscSegmenter::Impl::LinkTopAndSplit(const cv::Mat& bgr, Segmentation& out) {
  const int top = level_count - 1;
  Level& T = levels[top];
  const int total = static_cast<int>(T.ces.size());
  // Top: link all overlapping similar code elements of the remaining islands.
  uf.Reset(total);
  for (int j = T.j0; j < T.j0 + T.nj; ++j) {
    for (int i = T.i0; i < T.i0 + T.ni; ++i) {
      const int a = T.Index(i, j);
      if (T.count[a] == 0) continue;
      for (int k = 0; k < 3; ++k) {
        const int b = T.Index(i + kDq[k], j + kDr[k]);
        if (b < 0 || T.count[b] == 0) continue;
        ForEachOverlap(top, i, j, k, [&](int pa, int pb) {
          if (uf.Find(pa) == uf.Find(pb)) return;
          const CodeElement& ca = T.ces[pa];
          const CodeElement& cb = T.ces[pb];
          if (link_similar.Similar(ca.h, ca.s, ca.v, cb.h, cb.s, cb.v)) uf.Union(pa, pb);
        });
      }
    }
  }
  // Regions: one per linked set at the top, with accumulated colour sums.
  std::vector<cv::Vec3f> region_mean;
  std::vector<float> region_weight;
  root_to_ce.assign(total, -1);
  for (int c = 0; c < total; ++c) {
    const int root = uf.Find(c);
    if (root_to_ce[root] < 0) {
      root_to_ce[root] = static_cast<int>(region_mean.size());
      region_mean.emplace_back(0, 0, 0);
      region_weight.push_back(0);
    }
    const int r = root_to_ce[root];
    T.ces[c].label = r;
    region_mean[r] += cv::Vec3f(T.ces[c].sum_b, T.ces[c].sum_g, T.ces[c].sum_r);
    region_weight[r] += T.ces[c].weight;
  }
  for (std::size_t r = 0; r < region_mean.size(); ++r) region_mean[r] *= 1.0f / region_weight[r];

  // Split, top down: an element with two parents in different regions goes to the region
  // whose mean colour is nearest to its own.
  const auto choose = [&](int la, int lb, const cv::Vec3f& colour) {
    if (la < 0) return lb;
    if (lb < 0 || la == lb) return la;
    return Dist2(colour, region_mean[la]) <= Dist2(colour, region_mean[lb]) ? la : lb;
  };
  for (int n = top - 1; n >= 0; --n) {
    Level& L = levels[n];
    const Level& U = levels[n + 1];
    for (CodeElement& ce : L.ces) {
      const int la = ce.parent[0] >= 0 ? U.ces[ce.parent[0]].label : -1;
      const int lb = ce.parent[1] >= 0 ? U.ces[ce.parent[1]].label : -1;
      const float inv = 1.0f / ce.weight;
      ce.label = choose(la, lb, cv::Vec3f(ce.sum_b * inv, ce.sum_g * inv, ce.sum_r * inv));
    }
  }
  // Pixels take the label of their level-0 code element(s), splitting shared pixels alike.
  out.labels.create(rows, cols, CV_32SC1);
  const Level& L0 = levels[0];
  std::vector<int> remap(region_mean.size(), -1);
  int next = 0;
  for (int y = 0; y < rows; ++y) {
    const cv::Vec3b* src = bgr.ptr<cv::Vec3b>(y);
    std::int32_t* dst = out.labels.ptr<std::int32_t>(y);
    for (int x = 0; x < cols; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * cols + x;
      const int ca = pixel_ce[2 * p], cb = pixel_ce[2 * p + 1];
      const int la = ca >= 0 ? L0.ces[ca].label : -1;
      const int lb = cb >= 0 ? L0.ces[cb].label : -1;
      const int label =
          (lb < 0 || la == lb) ? la : choose(la, lb, cv::Vec3f(src[x][0], src[x][1], src[x][2]));
      if (remap[label] < 0) remap[label] = next++;
      dst[x] = remap[label];
    }
  }
  // Region statistics from the final pixel labels.
  out.regions.assign(next, Segmentation::Region{});
  std::vector<cv::Point> lo(next, cv::Point(cols, rows)), hi(next, cv::Point(-1, -1));
  for (int y = 0; y < rows; ++y) {
    const cv::Vec3b* src = bgr.ptr<cv::Vec3b>(y);
    const std::int32_t* lab = out.labels.ptr<std::int32_t>(y);
    for (int x = 0; x < cols; ++x) {
      Segmentation::Region& r = out.regions[lab[x]];
      r.pixels += 1;
      r.mean_bgr += cv::Vec3d(src[x][0], src[x][1], src[x][2]);
      lo[lab[x]].x = std::min(lo[lab[x]].x, x);
      lo[lab[x]].y = std::min(lo[lab[x]].y, y);
      hi[lab[x]].x = std::max(hi[lab[x]].x, x);
      hi[lab[x]].y = std::max(hi[lab[x]].y, y);
    }
  }
  for (int r = 0; r < next; ++r) {
    out.regions[r].mean_bgr *= 1.0 / out.regions[r].pixels;
    out.regions[r].bbox = cv::Rect(lo[r], hi[r] + cv::Point(1, 1));
  }
}

void CscSegmenter::Impl::MergeSmallRegions(const cv::Mat& bgr, Segmentation& out) const {
  const int min_px = options.min_region_px;
  const int n = static_cast<int>(out.regions.size());
  if (min_px <= 1 || n <= 1) return;
  // Region adjacency with the number of 4-neighbour contacts.
  std::vector<std::vector<int>> neighbours(n);
  for (int y = 0; y < rows; ++y) {
    const std::int32_t* lab = out.labels.ptr<std::int32_t>(y);
    const std::int32_t* below = y + 1 < rows ? out.labels.ptr<std::int32_t>(y + 1) : nullptr;
    // Consecutive repeats of the same contact are skipped (runs along a boundary).
    std::int64_t last_h = -1, last_v = -1;
    for (int x = 0; x < cols; ++x) {
      const int a = lab[x];
      if (x + 1 < cols && lab[x + 1] != a && Pair(a, lab[x + 1]) != last_h) {
        last_h = Pair(a, lab[x + 1]);
        neighbours[a].push_back(lab[x + 1]);
        neighbours[lab[x + 1]].push_back(a);
      }
      if (below && below[x] != a && Pair(a, below[x]) != last_v) {
        last_v = Pair(a, below[x]);
        neighbours[a].push_back(below[x]);
        neighbours[below[x]].push_back(a);
      }
    }
  }
  for (auto& v : neighbours) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  // Smallest regions first: join the neighbour (through merges so far) with the nearest mean.
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return out.regions[a].pixels < out.regions[b].pixels; });
  UnionFind merged;
  merged.Reset(n);
  std::vector<cv::Vec3d> sum(n);
  std::vector<int> size(n);
  for (int r = 0; r < n; ++r) {
    sum[r] = out.regions[r].mean_bgr * out.regions[r].pixels;
    size[r] = out.regions[r].pixels;
  }
  for (int r : order) {
    const int root = merged.Find(r);
    if (size[root] >= min_px) continue;
    const cv::Vec3d mean = sum[root] / size[root];
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    for (int nb : neighbours[r]) {
      const int nr = merged.Find(nb);
      if (nr == root) continue;
      const cv::Vec3d d = mean - sum[nr] / size[nr];
      const double dist = d.dot(d);
      if (dist < best_d) {
        best_d = dist;
        best = nr;
      }
    }
    if (best < 0) continue;
    merged.Union(root, best);
    const int new_root = merged.Find(root);
    const int other = new_root == root ? best : root;
    sum[new_root] += sum[other];
    size[new_root] += size[other];
    // The merged region inherits the small one's adjacencies.
    if (new_root != r)
      neighbours[new_root].insert(neighbours[new_root].end(), neighbours[r].begin(),
                                  neighbours[r].end());
  }
  // Compact labels and recompute statistics.
  std::vector<int> remap(n, -1);
  int next = 0;
  for (int r = 0; r < n; ++r) {
    const int root = merged.Find(r);
    if (remap[root] < 0) remap[root] = next++;
  }
  std::vector<Segmentation::Region> regions(next);
  std::vector<cv::Point> lo(next, cv::Point(cols, rows)), hi(next, cv::Point(-1, -1));
  for (int y = 0; y < rows; ++y) {
    const cv::Vec3b* src = bgr.ptr<cv::Vec3b>(y);
    std::int32_t* lab = out.labels.ptr<std::int32_t>(y);
    for (int x = 0; x < cols; ++x) {
      const int l = remap[merged.Find(lab[x])];
      lab[x] = l;
      regions[l].pixels += 1;
      regions[l].mean_bgr += cv::Vec3d(src[x][0], src[x][1], src[x][2]);
      lo[l].x = std::min(lo[l].x, x);
      lo[l].y = std::min(lo[l].y, y);
      hi[l].x = std::max(hi[l].x, x);
      hi[l].y = std::max(hi[l].y, y);
    }
  }
  for (int r = 0; r < next; ++r) {
    regions[r].mean_bgr *= 1.0 / regions[r].pixels;
    regions[r].bbox = cv::Rect(lo[r], hi[r] + cv::Point(1, 1));
  }
  out.regions = std::move(regions);
}

CscSegmenter::CscSegmenter(const CscOptions& options) : impl_(new Impl(options)) {}
CscSegmenter::~CscSegmenter() { delete impl_; }
int CscSegmenter::levels() const { return impl_->level_count; }

void CscSegmenter::Segment(const cv::Mat& bgr, Segmentation& out) {
  if (bgr.type() != CV_8UC3)
    throw std::invalid_argument("CscSegmenter: image must be CV_8UC3 (BGR), got type " +
                                std::to_string(bgr.type()));
  if (bgr.empty()) throw std::invalid_argument("CscSegmenter: empty image");
  Impl& m = *impl_;
  const cv::Mat image = bgr.isContinuous() ? bgr : bgr.clone();
  m.rows = image.rows;
  m.cols = image.cols;
  // Axial origin near the image centre keeps the top of the hierarchy small.
  m.row0 = (m.rows / 2) & ~1;
  m.col0 = m.cols / 2;
  cv::cvtColor(image, m.hsv, cv::COLOR_BGR2HSV_FULL);
  if (m.levels.empty()) m.levels.resize(1);
  m.BuildLevel0(image);
  // Build levels until at most 3 x 3 islands remain; the top links those directly.
  int n = 0;
  while (m.levels[n].ni > 3 || m.levels[n].nj > 3) {
    if (static_cast<int>(m.levels.size()) < n + 2) m.levels.resize(n + 2);
    m.BuildNextLevel(n);
    ++n;
  }
  m.level_count = n + 1;
  m.LinkTopAndSplit(image, out);
  m.MergeSmallRegions(image, out);
}

}  // namespace roughscan::core
