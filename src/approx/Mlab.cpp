// Multi-layer alpha blending (Salvi and Vaidyanathan 2014): k layers of premultiplied colour and
// transmittance kept sorted by depth; a fragment that makes k + 1 merges the two farthest, the
// nearer of them in front. Order-dependent once a pixel holds more than k fragments.
#include <array>

#include "approx/ApproxMethods.h"

namespace deepimage::approx {
namespace {

struct Layer {
  uint64_t key;  // the depth (then colour) of the layer's nearest fragment: Fragment::key order
  glm::vec3 color;
  float transmittance;
};

}  // namespace

glm::vec4 resolveMlab(uint32_t k, std::span<const Fragment> arrival, glm::vec4 background) {
  std::array<Layer, kMaxK + 1> layers;
  uint32_t n = 0;
  for (const Fragment& fragment : arrival) {
    const glm::vec4 f = unpackSrgb8Alpha8(fragment.rgba);
    const Layer incoming{fragment.key(), glm::vec3(f) * f.a, 1.0f - f.a};
    uint32_t i = n;
    for (; i > 0 && layers[i - 1].key > incoming.key; --i) layers[i] = layers[i - 1];
    layers[i] = incoming;
    if (++n > k) {
      Layer& front = layers[k - 1];
      const Layer& back = layers[k];
      front.color += back.color * front.transmittance;
      front.transmittance *= back.transmittance;
      n = k;
    }
  }
  glm::vec3 color(0.0f);
  float transmittance = 1.0f;
  for (uint32_t i = 0; i < n; ++i) {
    color += layers[i].color * transmittance;
    transmittance *= layers[i].transmittance;
  }
  return overBackground(color, transmittance, background);
}

}  // namespace deepimage::approx
