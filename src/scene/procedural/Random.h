#pragma once
// A small deterministic PRNG for the procedural scenes. SplitMix64 (Steele, Lea and Flood 2014):
// the same seed gives the same scene on every platform and standard library, which
// std::random_device and the std::uniform_*_distribution adaptors do not guarantee.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>

namespace deepimage::procedural {

class Random {
 public:
  explicit Random(uint64_t seed) : mState(seed) {}

  uint64_t nextU64() {
    uint64_t z = (mState += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  uint32_t nextU32() { return static_cast<uint32_t>(nextU64() >> 32); }

  // [0, 1) with 24 bits: every value is exactly representable as a float.
  float uniform() { return static_cast<float>(nextU64() >> 40) * (1.0f / 16777216.0f); }
  float uniform(float lo, float hi) { return lo + (hi - lo) * uniform(); }

  // An integer in [lo, hi], by multiply-shift (no modulo bias worth worrying about here).
  int uniformInt(int lo, int hi) {
    const uint64_t span = static_cast<uint64_t>(static_cast<int64_t>(hi) - lo + 1);
    return lo + static_cast<int>((static_cast<uint64_t>(nextU32()) * span) >> 32);
  }

  bool chance(float probability) { return uniform() < probability; }

  // Standard normal by Box-Muller; the second value is discarded to keep the state simple.
  float normal() {
    const float u1 = 1.0f - uniform();  // (0, 1]: log is finite
    const float u2 = uniform();
    return std::sqrt(-2.0f * std::log(u1)) * std::cos(6.28318530718f * u2);
  }

  // Uniform on the unit sphere (Archimedes: z uniform in [-1, 1], angle uniform).
  glm::vec3 unitVector() {
    const float z = uniform(-1.0f, 1.0f);
    const float phi = uniform(0.0f, 6.28318530718f);
    const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }

  // Uniform in the unit ball, by rejection.
  glm::vec3 inUnitBall() {
    for (;;) {
      const glm::vec3 p(uniform(-1.0f, 1.0f), uniform(-1.0f, 1.0f), uniform(-1.0f, 1.0f));
      if (glm::dot(p, p) <= 1.0f) return p;
    }
  }

 private:
  uint64_t mState;
};

}  // namespace deepimage::procedural
