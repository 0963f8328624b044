// Adaptive transparency (Salvi, Montgomery and Lefohn 2011): pass one builds each pixel's
// visibility function, a step function of at most n nodes (depth, transmittance behind it);
// a fragment that makes n + 1 nodes removes the node whose removal changes the area under the
// curve least, folding it into the node in front. Pass two shades each fragment by the
// function's transmittance in front of it. Order-dependent once a pixel has over n fragments.
#include <array>
#include <limits>

#include "approx/ApproxMethods.h"

namespace deepimage::approx {
namespace {

struct Node {
  uint64_t key;  // Fragment::key order: depth, then colour
  float transmittance;
};

}  // namespace

glm::vec4 resolveAdaptive(uint32_t nodes, std::span<const Fragment> arrival, glm::vec4 background) {
  std::array<Node, kMaxK + 1> v;
  uint32_t n = 0;
  for (const Fragment& fragment : arrival) {
    const float a = unpackSrgb8Alpha8(fragment.rgba).a;
    const uint64_t key = fragment.key();
    uint32_t p = n;
    for (; p > 0 && v[p - 1].key > key; --p) v[p] = v[p - 1];
    for (uint32_t i = p + 1; i <= n; ++i) v[i].transmittance *= 1.0f - a;
    v[p] = {key, (p > 0 ? v[p - 1].transmittance : 1.0f) * (1.0f - a)};
    if (++n <= nodes) continue;
    // The node whose step, widened back to its predecessor's depth, adds the least area.
    uint32_t best = 1;
    float bestArea = std::numeric_limits<float>::infinity();
    for (uint32_t i = 1; i < n; ++i) {
      const float width = Fragment::fromKey(v[i].key).depth - Fragment::fromKey(v[i - 1].key).depth;
      const float area = width * (v[i - 1].transmittance - v[i].transmittance);
      if (area < bestArea) {
        bestArea = area;
        best = i;
      }
    }
    v[best - 1].transmittance = v[best].transmittance;
    for (uint32_t i = best; i + 1 < n; ++i) v[i] = v[i + 1];
    --n;
  }
  // Pass two: the transmittance strictly in front of each fragment.
  glm::vec3 color(0.0f);
  for (const Fragment& fragment : arrival) {
    const glm::vec4 f = unpackSrgb8Alpha8(fragment.rgba);
    const uint64_t key = fragment.key();
    float t = 1.0f;
    for (uint32_t i = 0; i < n && v[i].key < key; ++i) t = v[i].transmittance;
    color += glm::vec3(f) * (f.a * t);
  }
  return overBackground(color, n > 0 ? v[n - 1].transmittance : 1.0f, background);
}

}  // namespace deepimage::approx
