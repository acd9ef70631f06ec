// Seeded random streams: every random source of the simulator (terrain per class, texture,
// platform jitter, sensor noise) draws from its own stream derived from the scenario seed
// and a fixed stream id, so adding draws to one source never changes another. Sensor
// noise uses a counter-based generator (a hash of seed, stream, frame and pixel) so that
// parallel rendering gives the same images bit for bit regardless of thread scheduling.
#pragma once

#include <cstdint>
#include <random>

namespace roughscan::sim {

// Fixed stream ids (never renumber: that would change every scenario's images).
enum class Stream : std::uint64_t {
  kTerrainTexture = 1,
  kTerrainFbm = 2,
  kTerrainSmooth = 10,
  kTerrainDirt = 11,
  kTerrainGrass = 12,
  kTerrainMulch = 13,
  kTerrainGravel = 14,
  kTerrainCoarseGravel = 15,
  kTerrainRoughPaper = 16,
  kPlatformJitter = 100,
  kPlatformVibration = 101,
  kSensorNoise = 200,
  kLaserSpeckle = 201,
};

// SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
constexpr std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Seed of stream `id` (optionally a sub-stream) for scenario seed `seed`.
constexpr std::uint64_t StreamSeed(std::uint64_t seed, Stream id, std::uint64_t sub = 0) {
  return Mix64(Mix64(seed) ^ Mix64(static_cast<std::uint64_t>(id) * 0x100000001B3ULL + sub));
}

inline std::mt19937_64 MakeStream(std::uint64_t seed, Stream id, std::uint64_t sub = 0) {
  return std::mt19937_64(StreamSeed(seed, id, sub));
}

// Counter-based uniform in [0, 1): a pure function of (key, counter).
inline double CounterUniform(std::uint64_t key, std::uint64_t counter) {
  return static_cast<double>(Mix64(key ^ Mix64(counter)) >> 11) * 0x1.0p-53;
}

}  // namespace roughscan::sim
