// Rays depth of field (depth-peeled layers marched by jittered lens rays) on small hand-built
// deep images.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "DofTestScenes.h"
#include "deepimage/DofHfr.h"
#include "deepimage/DofRays.h"
#include "deepimage/Error.h"
#include "dof/LensSamples.h"

namespace deepimage {
namespace {

using test::dofLensFor;
using test::makeDofDeep;

TEST(DofRays, InFocusPlaneIsUnchanged) {
  // Every ray of a pixel meets the focus plane at that pixel; the opaque plane hides the
  // blurred one behind it.
  constexpr int w = 40, h = 28;
  const auto [colours, deep] = test::focusPlaneOverGreen(w, h);
  RaysStats stats;
  const Image out = renderRays(deep, dofLensFor(6.0f, 4.0f, h), {}, &stats);
  EXPECT_EQ(stats.rays, uint64_t(w * h * 16));
  EXPECT_EQ(stats.hits, stats.rays);  // one surface a ray: the plane, opaque
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec4 want = unpackSrgb8Alpha8(colours[size_t(y * w + x)]);
      for (int c = 0; c < 4; ++c)
        ASSERT_NEAR(out.at(x, y)[c], want[c], 1e-5f) << x << "," << y << " channel " << c;
    }
}

// An out-of-focus wall: every ray meets it, and positions past the image's edges read the edge
// pixel (clamp to edge), so the wall keeps its colour out to the corners.
TEST(DofRays, ConstantWallKeepsItsBrightnessToTheEdges) {
  constexpr int w = 48, h = 32;
  const uint32_t colour = 0xff40a0c0u;
  const DeepImage deep = test::constantWall(w, h, colour, 2.0f);
  const glm::vec4 want = unpackSrgb8Alpha8(colour);
  for (float radius : {3.0f, 11.0f}) {
    const Image out = renderRays(deep, dofLensFor(radius, 2.0f, h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 4; ++c)
          ASSERT_NEAR(out.at(x, y)[c], want[c], 1e-5f) << radius << ": " << x << "," << y;
  }
}

// A single white point: a pixel sees it where one of its rays meets the point's pixel, so its
// light lands within the CoC radius (plus the half-diagonal of a pixel) with all its energy.
void expectSpreadToRadius(float radius, float u) {
  constexpr int w = 64, h = 64;
  const DeepImage deep = test::brightPoint(w, h, 32, 32, u);
  RaysOptions options;
  options.rays = 256;  // 16x16 strata: enough rays that the disc is filled, not speckled
  const Image out = renderRays(deep, dofLensFor(radius, u, h), options);
  float farthest = 0.0f, total = 0.0f, moment = 0.0f;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float a = out.at(x, y).a, d = std::hypot(float(x - 32), float(y - 32));
      EXPECT_NEAR(out.at(x, y).r, a, 1e-6f);
      total += a;
      moment += a * d * d;
      if (a > 0.0f) farthest = std::max(farthest, d);
    }
  EXPECT_LE(farthest, radius + 0.75f);
  EXPECT_GE(farthest, radius - 1.0f);
  EXPECT_NEAR(total, 1.0f, 0.1f);
  // A flat disc of radius R has mean squared distance R^2 / 2 (a bell would have much less).
  EXPECT_NEAR(moment / total, radius * radius / 2.0f, 0.15f * radius * radius / 2.0f);
}

TEST(DofRays, BrightPointSpreadsToItsCocBehindFocus) {
  expectSpreadToRadius(10.0f, 3.0f);
}
TEST(DofRays, BrightPointSpreadsToItsCocInFrontOfFocus) {
  expectSpreadToRadius(7.0f, 0.5f);
}

TEST(DofRays, TwoPlanesMatchHfrWithinTolerance) {
  // A blurred near plane over the left half of a far one. Away from the near plane's blurred
  // edge both methods give the planes' colours; across it their profiles differ (HFR's soft
  // disc edge against the rays' hard lens), by at most 0.005 on average over the image.
  const DeepImage deep = test::twoPlanes();
  const ThinLens lens = test::twoPlaneLens();
  const Image rays = renderRays(deep, lens);
  const Image hfr = renderHfr(deep, lens);
  const test::TwoPlaneDistance d = test::twoPlaneDistance(rays, hfr);
  EXPECT_LT(d.awayFromEdge, 0.002f);  // measured 0.00023 (half-float discs in HFR)
  EXPECT_LT(d.mean, 0.005);           // measured 0.0019-0.0020
}

TEST(DofRays, EmptyImageAndClosedApertureAreExact) {
  // No fragments: nothing to hit. A closed aperture: every ray is the pinhole's, so the image is
  // the first four layers composited front to back at each pixel.
  const DeepImage empty = makeDofDeep(8, 6, [](int, int) { return std::vector<Fragment>{}; });
  for (const glm::vec4& p : renderRays(empty, test::twoPlaneLens()).pixels)
    EXPECT_EQ(p, glm::vec4(0.0f));
  const DeepImage deep = makeDofDeep(8, 6, [](int x, int) {
    return std::vector<Fragment>{{0x80ff0000u, 1.0f + float(x)}, {0xff0000ffu, 20.0f}};
  });
  const ThinLens pinhole({.apertureDiameter = 0.0f, .focusDistance = 1.0f}, 90.0f, 6);
  const glm::vec4 front = unpackSrgb8Alpha8(0x80ff0000u), back = unpackSrgb8Alpha8(0xff0000ffu);
  const glm::vec4 want = front.a * glm::vec4(glm::vec3(front), 1.0f) +
                         (1.0f - front.a) * back.a * glm::vec4(glm::vec3(back), 1.0f);
  for (const glm::vec4& p : renderRays(deep, pinhole).pixels)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(p[c], want[c], 1e-6f);
}

TEST(DofRays, LensSamplesCoverTheDiscEvenly) {
  // Both sampling paths (a square grid for 16 and 4096, Latin-hypercube strata for 10 and 4000):
  // inside the unit disc, the same for a seed, and area-preserving (a quarter of the points
  // within radius 1/2, half of them on the right).
  for (int count : {16, 10, 4096, 4000}) {
    std::vector<glm::vec2> a, b, c;
    dof::lensSamples(42, count, a);
    dof::lensSamples(42, count, b);
    dof::lensSamples(43, count, c);
    ASSERT_EQ(a.size(), size_t(count));
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c);
    int inner = 0, right = 0;
    for (const glm::vec2 p : a) {
      EXPECT_LE(glm::length(p), 1.0f + 1e-6f);
      inner += glm::length(p) < 0.5f;
      right += p.x > 0.0f;
    }
    if (count >= 4000) {
      EXPECT_NEAR(float(inner) / float(count), 0.25f, 0.02f) << count;
      EXPECT_NEAR(float(right) / float(count), 0.5f, 0.02f) << count;
    }
  }
}

TEST(DofRays, SameImageOnAnyThreadCount) {
  const DeepImage deep = test::twoPlanes();
  RaysOptions one, two;
  one.threads = 1;
  two.threads = 2;
  EXPECT_EQ(renderRays(deep, test::twoPlaneLens(), one).pixels,
            renderRays(deep, test::twoPlaneLens(), two).pixels);
}

TEST(DofRays, RefusesBadOptionsAndUnsortedInput) {
  const DeepImage deep = test::twoPlanes();
  const ThinLens lens = test::twoPlaneLens();
  for (auto bad : {RaysOptions{.layers = 0}, RaysOptions{.rays = 0}, RaysOptions{.maxSteps = 0},
                   RaysOptions{.refinements = -1}, RaysOptions{.threads = -1}})
    EXPECT_THROW(renderRays(deep, lens, bad), Error);
  DeepImage unsorted(1, 1, {0, 2}, {{0xffffffffu, 3.0f}, {0xffffffffu, 2.0f}});
  EXPECT_THROW(renderRays(unsorted, lens), Error);
}

}  // namespace
}  // namespace deepimage
