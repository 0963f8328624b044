// Homogeneous clipping against the near and far planes, including vertices behind the eye.
#include <gtest/gtest.h>

#include "GroundPlane.h"

namespace deepimage::test {
namespace {

TEST(Clipping, GroundPlaneThroughTheEyeIsCutAtNearAndFar) {
  GroundPlane g;
  // The quad starts behind the camera (w < 0 there) and runs past the far plane.
  const Scene s = GroundPlane::quad(-500.0f, 500.0f, 40.0f, -400.0f);
  const DeepImage deep = captureAll(s, g.view(), g.kW, g.kH);
  int covered = 0;
  for (int y = 0; y < g.kH; ++y)
    for (int x = 0; x < g.kW; ++x) {
      const size_t p = size_t(y) * g.kW + size_t(x);
      const auto hit = GroundPlane::hit(x, y);
      const float depth = hit ? -hit->z : -1.0f;
      const bool expected = hit && depth >= g.nearPlane && depth <= g.farPlane;
      const bool nearBoundary = hit && (std::abs(depth - g.farPlane) < 0.02f * g.farPlane ||
                                        std::abs(depth - g.nearPlane) < 0.02f * g.nearPlane);
      if (nearBoundary) continue;
      ASSERT_EQ(deep.count(p), expected ? 1u : 0u) << x << "," << y << " depth " << depth;
      for (const Fragment& f : deep.pixel(p)) {
        EXPECT_GE(f.depth, g.nearPlane * 0.999f);
        EXPECT_LE(f.depth, g.farPlane * 1.001f);
      }
      covered += expected;
    }
  EXPECT_GT(covered, g.kW * g.kH / 4);
}

TEST(Clipping, TrianglesBehindTheEyeOrBeyondFarVanish) {
  GroundPlane g;
  EXPECT_EQ(
      captureAll(GroundPlane::quad(-50, 50, 10.0f, 1.0f), g.view(), g.kW, g.kH).fragmentCount(),
      0u);
  EXPECT_EQ(captureAll(GroundPlane::quad(-50, 50, -150.0f, -300.0f), g.view(), g.kW, g.kH)
                .fragmentCount(),
            0u);
}

TEST(Clipping, HugeTrianglesAreClippedToTheGuardBandWithoutOverflow) {
  // Vertices millions of pixels away: coverage must still be exact inside the viewport.
  Scene s = triangleScene({{-4e6f, -4e6f, 0}, {4e6f, -4e6f, 0}, {0, 4e6f, 0}}, {0, 1, 2});
  const DeepImage deep = captureAll(s, pixelView(64, 48), 64, 48);
  for (size_t p = 0; p < deep.pixelCount(); ++p) ASSERT_EQ(deep.count(p), 1u) << p;
}

}  // namespace
}  // namespace deepimage::test
