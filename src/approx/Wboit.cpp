// Weighted blended OIT (McGuire and Bavoil 2013, eq 6): a weighted average of the fragments'
// premultiplied colours, scaled by the exact total coverage 1 - prod(1 - alpha_i).
#include <algorithm>
#include <cmath>

#include "approx/ApproxMethods.h"

namespace deepimage::approx {

namespace {

// Integer powers by multiplication: std::pow costs more than the rest of a fragment's work.
float sq(float x) {
  return x * x;
}
float cube(float x) {
  return x * x * x;
}

}  // namespace

float wboitWeight(const ApproxTechnique& t, float z, float alpha) {
  const float az = std::fabs(z);
  float w = 0.0f;
  switch (t.weight) {
    case WboitWeight::Eq7: w = 10.0f / (1e-5f + sq(az / 5.0f) + cube(sq(az / 200.0f))); break;
    case WboitWeight::Eq8: w = 10.0f / (1e-5f + cube(az / 10.0f) + cube(sq(az / 200.0f))); break;
    case WboitWeight::Eq9: w = 0.03f / (1e-5f + sq(sq(az / 200.0f))); break;
    case WboitWeight::Eq10: {
      // d(z): OpenGL's window-space depth of eye distance z, 0 at the near plane, 1 at the far.
      const float n = t.nearPlane, f = t.farPlane;
      const float d = std::clamp(f * (az - n) / (az * (f - n)), 0.0f, 1.0f);
      return alpha * std::max(1e-2f, 3e3f * cube(1.0f - d));
    }
  }
  return alpha * std::clamp(w, 1e-2f, 3e3f);
}

glm::vec4 resolveWboit(const ApproxTechnique& t, std::span<const Fragment> arrival,
                       glm::vec4 background) {
  glm::vec3 sumColor(0.0f);
  float sumAlpha = 0.0f;
  float revealage = 1.0f;
  for (const Fragment& fragment : arrival) {
    const glm::vec4 f = unpackSrgb8Alpha8(fragment.rgba);
    const float w = wboitWeight(t, fragment.depth, f.a);
    sumColor += glm::vec3(f) * (f.a * w);
    sumAlpha += f.a * w;
    revealage *= 1.0f - f.a;
  }
  // Every weight is at least 0.01 alpha, so the sum is 0 only when no fragment covers anything.
  const glm::vec3 color =
      sumAlpha > 0.0f ? sumColor / sumAlpha * (1.0f - revealage) : glm::vec3(0.0f);
  return overBackground(color, revealage, background);
}

}  // namespace deepimage::approx
