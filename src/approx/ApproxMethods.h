#pragma once
// One function per approximation: a pixel's fragments in arrival order to its premultiplied
// colour over the background. ApproxTechnique.cpp dispatches to them.
#include <glm/glm.hpp>
#include <span>

#include "deepimage/ApproxOit.h"

namespace deepimage::approx {

// The most layers, fragments or nodes a method keeps (parseApproxTechnique's bound).
inline constexpr uint32_t kMaxK = 64;

// Premultiplied colour of the transparent stack and its transmittance, over the background.
inline glm::vec4 overBackground(glm::vec3 color, float transmittance, glm::vec4 background) {
  return {color + glm::vec3(background) * transmittance,
          1.0f - transmittance * (1.0f - background.a)};
}

glm::vec4 resolveWboit(const ApproxTechnique& t, std::span<const Fragment> arrival,
                       glm::vec4 background);
glm::vec4 resolveMlab(uint32_t k, std::span<const Fragment> arrival, glm::vec4 background);
glm::vec4 resolveKBuffer(uint32_t k, std::span<const Fragment> arrival, glm::vec4 background);
glm::vec4 resolveAdaptive(uint32_t nodes, std::span<const Fragment> arrival, glm::vec4 background);

// t.k is the number of power moments (4).
glm::vec4 resolveMoments(const ApproxTechnique& t, std::span<const Fragment> arrival,
                         glm::vec4 background);

// McGuire and Bavoil's weight w(z, alpha) for eye-space depth z (eq 7-10).
float wboitWeight(const ApproxTechnique& t, float z, float alpha);

}  // namespace deepimage::approx
