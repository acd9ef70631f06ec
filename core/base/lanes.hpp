// Four doubles as one value (GCC/Clang vector extension), for loops over long profiles that
// must vectorise without -ffast-math: a sum kept in four lanes is a fixed summation order,
// which the compiler may not invent itself. Every operation is lane-wise IEEE arithmetic, so a
// function compiled several times (target_clones: SSE2, AVX2) gives the same bits in
// each as long as no clone contracts a * b + c into an FMA (ROUGHSCAN_LANE_FUNCTION below).
#pragma once

#include <cstring>

// Lanes are passed and returned by value only between the inline helpers below and the lane
// functions of one source (never across a library boundary), so GCC's note that a 32-byte
// vector's calling convention differs with AVX does not apply: it is silenced for the
// sources that include this header (the note fires where a helper is inlined). GCC 12 still
// printed it in unity sources (a note, emitted where the pragma no longer reached), so the
// build also passes -Wno-psabi to GCC (CMakeLists.txt, roughscan_warnings).
#pragma GCC diagnostic ignored "-Wpsabi"

namespace roughscan::core {

// Four: one AVX2 register. (GCC 12 splits an 8-double vector's comparisons into scalar ones
// on AVX2, and a comparison of 4 doubles on SSE2: the default clone is correct but slower.)
inline constexpr int kLanes = 4;
typedef double Lanes __attribute__((vector_size(kLanes * sizeof(double))));
typedef long LaneMask __attribute__((vector_size(kLanes * sizeof(double))));

// Loads and stores of four consecutive doubles, unaligned.
[[gnu::always_inline]] inline Lanes LoadLanes(const double* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void StoreLanes(double* p, Lanes v) { std::memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline Lanes Broadcast(double s) { return Lanes{} + s; }
// 0, 1, 2, 3.
[[gnu::always_inline]] inline Lanes LaneIndex() { return Lanes{0, 1, 2, 3}; }

// The lanes' sum in a fixed order (pairwise).
[[gnu::always_inline]] inline double SumLanes(Lanes v) { return (v[0] + v[1]) + (v[2] + v[3]); }
// Per lane: a where `mask`, else b.
// Bitwise (a comparison gives all ones or zeros per lane), which every instruction set does
// in one or two instructions.
[[gnu::always_inline]] inline Lanes Select(LaneMask mask, Lanes a, Lanes b) {
  return reinterpret_cast<Lanes>((reinterpret_cast<LaneMask>(a) & mask) |
                                 (reinterpret_cast<LaneMask>(b) & ~mask));
}
// Per lane: true where v is finite (NaN and infinities: false), without a branch.
[[gnu::always_inline]] inline LaneMask FiniteLanes(Lanes v) { return (v - v) == Broadcast(0.0); }

}  // namespace roughscan::core

// For a function over Lanes (or a branch-free loop left to the vectoriser) that is compiled
// once per instruction set: the AVX2 clone is chosen at load time where the processor has it.
// Neither uses FMA (AVX2 does not imply it: no contraction of a * b + c), so both round alike.
// The helpers above are always inlined: a lane function must not call one compiled for
// another instruction set (a 32-byte vector is returned differently with and without AVX).
//
// Clang 14 (the sanitizer and fuzzing build, cmake --preset sanitize) refuses any call that
// passes a 32-byte vector between functions compiled for different instruction sets, even to
// an always_inline helper. There the lane functions are compiled once, for the base
// instruction set, and ROUGHSCAN_LANES_AVX2 is 0 (the hand-written AVX2 variants are left
// out): the same bits, since no variant contracts to FMA and every lane operation is IEEE.
#if defined(__clang__)
#define ROUGHSCAN_LANE_FUNCTION
#define ROUGHSCAN_LANES_AVX2 0
#else
#define ROUGHSCAN_LANE_FUNCTION __attribute__((target_clones("avx2", "default")))
#define ROUGHSCAN_LANES_AVX2 1
#endif
