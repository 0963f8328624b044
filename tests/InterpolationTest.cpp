// Perspective-correct interpolation of texture coordinates and eye depth, checked against the
// closed-form ray-plane intersection at every pixel centre.
#include <gtest/gtest.h>

#include "GroundPlane.h"

namespace deepimage::test {
namespace {

TEST(Interpolation, UvAndDepthArePerspectiveCorrect) {
  GroundPlane g;
  const float x0 = -80.0f, x1 = 80.0f, z0 = -1.0f, z1 = -120.0f;
  const DeepImage deep =
      captureAll(GroundPlane::quad(x0, x1, z0, z1), g.view(), g.kW, g.kH, 0, Shading::Uv);
  int checked = 0;
  float worstUv = 0.0f, worstDepth = 0.0f;
  for (int y = 0; y < g.kH; ++y)
    for (int x = 0; x < g.kW; ++x) {
      const auto hit = GroundPlane::hit(x, y);
      const auto frags = deep.pixel(size_t(y) * g.kW + size_t(x));
      if (!hit || frags.empty()) continue;
      const float u = (hit->x - x0) / (x1 - x0);
      const float v = (hit->z - z0) / (z1 - z0);
      if (u < 0.01f || u > 0.99f || v < 0.01f || v > 0.99f) continue;
      const glm::vec4 c = unpackRgba8(frags[0].rgba);
      worstUv = std::max({worstUv, std::abs(c.r - u), std::abs(c.g - v)});
      // Vertices snap to a sub-pixel grid, which near the horizon moves depth measurably:
      // accept the exact depth anywhere within 1/256 pixel (more than the snapping).
      float lo = 1e30f, hi = 0.0f;
      for (float dy : {-1.0f / 256.0f, 0.0f, 1.0f / 256.0f}) {
        const auto h = GroundPlane::hit(x, y, dy);
        if (!h) continue;
        lo = std::min(lo, -h->z);
        hi = std::max(hi, -h->z);
      }
      const float d = frags[0].depth;
      const float excess = d < lo ? lo - d : (d > hi ? d - hi : 0.0f);
      worstDepth = std::max(worstDepth, excess / lo);
      ++checked;
    }
  EXPECT_GT(checked, 1000);
  // RGBA8 quantisation allows half a step; affine interpolation would be off by far more.
  EXPECT_LE(worstUv, 1.01f / 255.0f);
  EXPECT_LE(worstDepth, 1e-4f);
}

TEST(Interpolation, OrthographicDepthIsLinearEyeDistance) {
  // A slanted triangle under the pixel camera: depth = 10 - z at every covered pixel.
  Scene s = triangleScene({{0, 0, -5}, {64, 0, 5}, {0, 48, 0}}, {0, 1, 2});
  const DeepImage deep = captureAll(s, pixelView(64, 48), 64, 48);
  size_t checked = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      for (const Fragment& f : deep.pixel(size_t(y) * 64 + size_t(x))) {
        // Plane through the three vertices: z = -5 + 10 * px / 64 + 5 * py / 48.
        const float px = float(x) + 0.5f, py = float(47 - y) + 0.5f;
        const float z = -5.0f + 10.0f * px / 64.0f + 5.0f * py / 48.0f;
        ASSERT_NEAR(f.depth, 10.0f - z, 1e-4f);
        ++checked;
      }
  // The triangle covers half the image, one fragment a pixel: the loop above checked them.
  EXPECT_GT(checked, size_t(64 * 48 / 2 - 64));
  EXPECT_EQ(checked, deep.fragmentCount());
}

}  // namespace
}  // namespace deepimage::test
