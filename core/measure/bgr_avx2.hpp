// Thirty-two interleaved 8-bit BGR pixels split into channel vectors with AVX2, for the
// kernels that read a camera frame row by row (the red plane, core/measure/frame_difference.cpp;
// the exposure metering, core/measure/exposure_control.cpp). Callers check
// __builtin_cpu_supports("avx2") at run time: the binary stays baseline x86-64.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#define ROUGHSCAN_BGR_AVX2 1

#include <array>
#include <cstdint>

#include <immintrin.h>

namespace roughscan::core::detail {

// Byte-shuffle masks that pick channel ch of sixteen BGR pixels out of their three 16-byte
// loads: byte j of load k's mask is 3 j + ch - 16 k where that lies in [0, 16), else 0x80
// (the shuffle writes zero), so the OR of the three shuffles holds the sixteen values.
using BgrPickMask = std::array<std::array<std::int8_t, 16>, 3>;
constexpr BgrPickMask MakeBgrPickMask(int ch) {
  BgrPickMask m{};
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 16; ++j) {
      const int at = 3 * j + ch - 16 * k;
      m[k][j] = static_cast<std::int8_t>(at >= 0 && at < 16 ? at : -128);
    }
  return m;
}
alignas(16) inline constexpr std::array<BgrPickMask, 3> kBgrPickMasks = {
    MakeBgrPickMask(0), MakeBgrPickMask(1), MakeBgrPickMask(2)};

// The helpers return 256-bit vectors; they are inlined into AVX2 functions only, never
// called across the baseline ABI, so GCC's note that such a return "changes the ABI" does
// not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

// The three shuffle masks of channel ch (0 blue, 1 green, 2 red), in both 128-bit lanes.
__attribute__((target("avx2"), always_inline)) inline void BgrChannelMasks(int ch, __m256i m[3]) {
  for (int k = 0; k < 3; ++k)
    m[k] = _mm256_broadcastsi128_si256(
        _mm_load_si128(reinterpret_cast<const __m128i*>(kBgrPickMasks[ch][k].data())));
}

// Pixels p[0 .. 32): lane 0 holds pixels 0..15 (bytes 0..47), lane 1 pixels 16..31 (bytes
// 48..95), each as three 16-byte loads.
__attribute__((target("avx2"), always_inline)) inline void LoadBgr32(const std::uint8_t* p,
                                                                     __m256i in[3]) {
  for (int k = 0; k < 3; ++k)
    in[k] = _mm256_loadu2_m128i(reinterpret_cast<const __m128i*>(p + 48 + 16 * k),
                                reinterpret_cast<const __m128i*>(p + 16 * k));
}

// One channel of the 32 pixels loaded by LoadBgr32, in pixel order: pixel j's channel ch
// is byte 3 j + ch, found in load floor((3 j + ch) / 16), so one shuffle per load.
__attribute__((target("avx2"), always_inline)) inline __m256i PickBgrChannel(const __m256i in[3],
                                                                             const __m256i m[3]) {
  return _mm256_or_si256(
      _mm256_or_si256(_mm256_shuffle_epi8(in[0], m[0]), _mm256_shuffle_epi8(in[1], m[1])),
      _mm256_shuffle_epi8(in[2], m[2]));
}

#pragma GCC diagnostic pop

}  // namespace roughscan::core::detail

#else
#define ROUGHSCAN_BGR_AVX2 0
#endif
