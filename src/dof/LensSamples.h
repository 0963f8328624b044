#pragma once
// Jittered points on the unit disc for the lens, the same for a pixel on every run and thread
// count: stratified in a square grid when the count is a square (16: 4x4), Latin-hypercube
// strata otherwise, then Shirley and Chiu's concentric map onto the disc.
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace deepimage::dof {

// A small counter-based generator: splitmix64 of a seed and a running count.
class PixelRandom {
 public:
  explicit PixelRandom(uint64_t seed)
      : mState(seed * 0x9e3779b97f4a7c15ull + 0x632be59bd9b4e019ull) {}
  uint64_t next() {
    uint64_t z = (mState += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  float uniform() { return float(next() >> 40) * (1.0f / 16777216.0f); }  // [0, 1)

 private:
  uint64_t mState;
};

// The concentric map of [0, 1)^2 onto the unit disc (area-preserving, little distortion).
glm::vec2 concentricDisc(glm::vec2 u);

// `count` jittered lens points for pixel `seed`, into out (resized).
void lensSamples(uint64_t seed, int count, std::vector<glm::vec2>& out);

}  // namespace deepimage::dof
