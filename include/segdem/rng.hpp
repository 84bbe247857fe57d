// Counter-based random numbers: a value is a pure function of (seed, stream, event, attempt,
// draw), so every rank can generate the same insertion without sharing generator state, and a
// restart only needs the counters.
#pragma once

#include <cstdint>

namespace segdem {

// SplitMix64 finaliser: a bijective avalanche mix of 64 bits.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct CounterRng {
  std::uint64_t seed = 0;
  std::uint64_t stream = 0; // which consumer: feed, pack, ...

  std::uint64_t bits(std::uint64_t event, std::uint64_t attempt, std::uint64_t draw) const {
    std::uint64_t h = mix64(seed ^ mix64(stream + 0x632BE59BD9B4E019ull));
    h = mix64(h ^ event);
    h = mix64(h ^ attempt);
    return mix64(h ^ draw);
  }
  // Uniform double in [0, 1) with 53 random bits.
  double uniform(std::uint64_t event, std::uint64_t attempt, std::uint64_t draw) const {
    return static_cast<double>(bits(event, attempt, draw) >> 11) * 0x1.0p-53;
  }
};

} // namespace segdem
