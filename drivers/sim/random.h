// Small seeded random-number helpers for the simulator (portable, bit-reproducible).
#pragma once

#include <cmath>
#include <cstdint>

namespace vcalib::sim {

/// SplitMix64 step: advances *state and returns 64 well-mixed bits.
inline uint64_t splitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// A stream seed derived from a scenario seed, a purpose tag and an index.
inline uint64_t streamSeed(uint64_t seed, uint64_t tag, uint64_t index) {
  uint64_t s = seed ^ (tag * 0xD1B54A32D192ED03ull);
  splitMix64(&s);
  s ^= index * 0x8CB92BA72F3D8DD7ull;
  return splitMix64(&s);
}

/// Deterministic generator: uniform and Gaussian doubles from SplitMix64.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t next() { return splitMix64(&state_); }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box-Muller).
  double gaussian() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  uint64_t state_;
};

}  // namespace vcalib::sim
