// Layers depth of field (CoC intervals of depth-peeled fragments, each blurred by a disc of its
// CoC and composited front to back) on small hand-built deep images.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "DofTestScenes.h"
#include "deepimage/DofHfr.h"
#include "deepimage/DofLayers.h"
#include "deepimage/Error.h"

namespace deepimage {
namespace {

using test::dofLensFor;
using test::makeDofDeep;

TEST(DofLayers, InFocusPlaneIsUnchanged) {
  // The interval holding the focus plane is not blurred; the opaque plane hides the blurred
  // interval behind it.
  constexpr int w = 40, h = 28;
  const auto [colours, deep] = test::focusPlaneOverGreen(w, h);
  LayersStats stats;
  const Image out = renderLayers(deep, dofLensFor(6.0f, 4.0f, h), {}, &stats);
  EXPECT_EQ(stats.layers, 2);  // 28 intervals, two of them holding fragments
  EXPECT_NEAR(stats.largestRadius, 6.0f, 6.0f / 28.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec4 want = unpackSrgb8Alpha8(colours[size_t(y * w + x)]);
      for (int c = 0; c < 4; ++c)
        ASSERT_NEAR(out.at(x, y)[c], want[c], 1e-6f) << x << "," << y << " channel " << c;
    }
}

// The blur is divided by the disc's pixels inside the image: a wall keeps its colour to the
// corners.
TEST(DofLayers, ConstantWallKeepsItsBrightnessToTheEdges) {
  constexpr int w = 48, h = 32;
  const uint32_t colour = 0xff40a0c0u;
  const DeepImage deep = test::constantWall(w, h, colour, 2.0f);
  const glm::vec4 want = unpackSrgb8Alpha8(colour);
  for (float radius : {3.0f, 11.0f}) {
    const Image out = renderLayers(deep, dofLensFor(radius, 2.0f, h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 4; ++c)
          ASSERT_NEAR(out.at(x, y)[c], want[c], 1e-5f) << radius << ": " << x << "," << y;
  }
}

// A single white point becomes a flat disc of its CoC radius holding all its light.
void expectDiscOfRadius(float radius, float u) {
  constexpr int w = 64, h = 64;
  const DeepImage deep = test::brightPoint(w, h, 32, 32, u);
  const Image out = renderLayers(deep, dofLensFor(radius, u, h));
  float farthest = 0.0f, total = 0.0f;
  const float centre = out.at(32, 32).a;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float a = out.at(x, y).a, d = std::hypot(float(x - 32), float(y - 32));
      EXPECT_NEAR(out.at(x, y).r, a, 1e-6f);
      total += a;
      if (a > 0.0f) {
        farthest = std::max(farthest, d);
        EXPECT_NEAR(a, centre, 1e-6f) << x << "," << y;  // flat: a disc, not a bell
      }
    }
  EXPECT_LE(farthest, radius + 1e-3f);
  EXPECT_GT(farthest, radius - 1.0f);
  EXPECT_NEAR(total, 1.0f, 1e-4f);
}

TEST(DofLayers, BrightPointBehindFocusBecomesADiscOfItsCoc) {
  expectDiscOfRadius(10.0f, 3.0f);
}
TEST(DofLayers, BrightPointInFrontOfFocusBecomesADiscOfItsCoc) {
  expectDiscOfRadius(7.0f, 0.5f);
}

TEST(DofLayers, TwoPlanesMatchHfrWithinTolerance) {
  // As for Rays: equal away from the near plane's blurred edge, close on average across it.
  const DeepImage deep = test::twoPlanes();
  const ThinLens lens = test::twoPlaneLens();
  const Image layers = renderLayers(deep, lens);
  const Image hfr = renderHfr(deep, lens);
  const test::TwoPlaneDistance d = test::twoPlaneDistance(layers, hfr);
  EXPECT_LT(d.awayFromEdge, 0.002f);  // measured 0.00023 (half-float discs in HFR)
  EXPECT_LT(d.mean, 0.005);           // measured 0.0019-0.0020
}

TEST(DofLayers, EmptyImageAndClosedApertureAreExact) {
  const DeepImage empty = makeDofDeep(8, 6, [](int, int) { return std::vector<Fragment>{}; });
  for (const glm::vec4& p : renderLayers(empty, test::twoPlaneLens()).pixels)
    EXPECT_EQ(p, glm::vec4(0.0f));
  // A closed aperture: every CoC is zero, one interval, no blur: the first four fragments of
  // each pixel composited front to back; the fifth is past the depth peeling.
  const DeepImage deep = makeDofDeep(8, 6, [](int x, int) {
    std::vector<Fragment> f;
    for (int i = 0; i < 5; ++i)
      f.push_back({0x80204060u + uint32_t(i * 0x10), 1.0f + float(x + i)});
    return f;
  });
  const ThinLens pinhole({.apertureDiameter = 0.0f, .focusDistance = 1.0f}, 90.0f, 6);
  const Image out = renderLayers(deep, pinhole);
  for (int x = 0; x < 8; ++x) {
    glm::vec4 want(0.0f);
    for (const Fragment& f : deep.pixel(size_t(x)).first(4)) {
      const glm::vec4 c = unpackSrgb8Alpha8(f.rgba);
      want += (1.0f - want.a) * c.a * glm::vec4(glm::vec3(c), 1.0f);
    }
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(out.at(x, 0)[c], want[c], 1e-6f) << x;
  }
}

TEST(DofLayers, SameImageOnAnyThreadCount) {
  const DeepImage deep = test::twoPlanes();
  LayersOptions one, two;
  one.threads = 1;
  two.threads = 2;
  EXPECT_EQ(renderLayers(deep, test::twoPlaneLens(), one).pixels,
            renderLayers(deep, test::twoPlaneLens(), two).pixels);
}

TEST(DofLayers, RefusesBadOptionsAndUnsortedInput) {
  const DeepImage deep = test::twoPlanes();
  const ThinLens lens = test::twoPlaneLens();
  EXPECT_THROW(renderLayers(deep, lens, {.layers = 0}), Error);
  EXPECT_THROW(renderLayers(deep, lens, {.threads = -1}), Error);
  DeepImage unsorted(1, 1, {0, 2}, {{0xffffffffu, 3.0f}, {0xffffffffu, 2.0f}});
  EXPECT_THROW(renderLayers(unsorted, lens), Error);
}

}  // namespace
}  // namespace deepimage
