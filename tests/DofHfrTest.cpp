// HFR depth of field on the CPU (thesis section 8.5) on small hand-built deep images.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "DofTestScenes.h"
#include "deepimage/DofHfr.h"
#include "deepimage/Error.h"
#include "deepimage/Fragment.h"

namespace deepimage {
namespace {

using test::dofLensFor;
using test::makeDofDeep;

TEST(DofHfr, InFocusPlaneIsUnchanged) {
  // A textured opaque plane at the focus distance in front of a blurred one: every pixel keeps
  // its own colour (half-float rounding aside) and nothing behind leaks through.
  constexpr int w = 40, h = 28;
  const auto [colours, deep] = test::focusPlaneOverGreen(w, h);
  const ThinLens lens = dofLensFor(6.0f, 4.0f, h);
  ASSERT_NEAR(lens.cocRadius(1.0f), 0.0f, 1e-6f);
  const Image out = renderHfr(deep, lens);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec4 want = unpackSrgb8Alpha8(colours[size_t(y * w + x)]);
      const glm::vec4 got = out.at(x, y);
      for (int c = 0; c < 4; ++c)
        ASSERT_NEAR(got[c], want[c], 1e-3f * std::max(want[c], 1e-2f))
            << "pixel " << x << "," << y << " channel " << c;
    }
}

// A single white point: its light spreads over a disc of the CoC's radius, no wider.
void expectDiscOfRadius(float radius, float u) {
  constexpr int w = 64, h = 64;
  const DeepImage deep = test::brightPoint(w, h, 32, 32, u);
  const ThinLens lens = dofLensFor(radius, u, h);
  ASSERT_NEAR(std::abs(lens.cocRadius(u)), radius, 1e-3f);
  const Image out = renderHfr(deep, lens);
  float farthest = 0.0f, total = 0.0f, centre = out.at(32, 32).a;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec4 p = out.at(x, y);
      EXPECT_NEAR(p.r, p.a, 1e-6f);  // white, premultiplied
      total += p.a;
      if (p.a > 0.0f) farthest = std::max(farthest, std::hypot(float(x - 32), float(y - 32)));
    }
  EXPECT_GT(farthest, radius - 1.0f);
  EXPECT_LE(farthest, radius + 1e-3f);
  EXPECT_NEAR(total, 1.0f, 0.02f);  // the point's light, all of it, spread thinner
  // Flat inside (a disc, not a bell): the ramp is 1 out to a third of the radius (H = 1.5).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot(float(x - 32), float(y - 32)) < radius / 3.0f - 0.5f) {
        EXPECT_NEAR(out.at(x, y).a, centre, 0.02f * centre) << x << "," << y;
      }
}

TEST(DofHfr, BrightPointBehindFocusBecomesADiscOfItsCoc) {
  expectDiscOfRadius(10.0f, 3.0f);
}
TEST(DofHfr, BrightPointInFrontOfFocusBecomesADiscOfItsCoc) {
  expectDiscOfRadius(7.0f, 0.5f);
}
TEST(DofHfr, SmallDiscsSpanTheCentreLevel) {
  expectDiscOfRadius(1.6f, 2.0f);
}

// A wall of one colour, out of focus: every pixel keeps the wall's colour, corners included,
// since each disc's light is divided among the pixels its size reaches inside the image.
void expectWallKeepsItsColour(float radius) {
  constexpr int w = 48, h = 32;
  const uint32_t colour = 0xff40a0c0u;
  const DeepImage deep = test::constantWall(w, h, colour, 2.0f);
  const Image out = renderHfr(deep, dofLensFor(radius, 2.0f, h));
  const glm::vec4 want = unpackSrgb8Alpha8(colour);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 4; ++c)
        ASSERT_NEAR(out.at(x, y)[c], want[c], 0.03f * want[c])
            << "pixel " << x << "," << y << " channel " << c;
}

TEST(DofHfr, ConstantWallKeepsItsBrightnessToTheEdges) {
  expectWallKeepsItsColour(3.0f);
  expectWallKeepsItsColour(11.0f);
}

TEST(DofHfr, MergingATransparentFragmentDoesNotDarkenColour) {
  // Six fragments a pixel into level 0's four discs: the transparent black ones (a texture's
  // cut-outs) merge with their neighbours, whose colour must stay as it is, not go to half.
  constexpr int w = 8, h = 8;
  const uint32_t colour = 0xff2080e0u;
  const DeepImage deep = makeDofDeep(w, h, [&](int, int) {
    return std::vector<Fragment>{{0x00000000u, 1.0f}, {colour, 1.0f},        {0x00000000u, 1.001f},
                                 {colour, 1.001f},    {0x00000000u, 1.002f}, {colour, 1.002f}};
  });
  const Image out = renderHfr(deep, dofLensFor(2.0f, 4.0f, h));
  const glm::vec4 want = unpackSrgb8Alpha8(colour);
  for (const glm::vec4& p : out.pixels) {
    ASSERT_NEAR(p.a, 1.0f, 1e-3f);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(p[c], want[c], 2e-3f) << c;
  }
}

TEST(DofHfr, RefusesAnUnsortedDeepImage) {
  DeepImage deep(1, 1, {0, 2}, {{0xffffffffu, 3.0f}, {0xffffffffu, 2.0f}});
  EXPECT_THROW(renderHfr(deep, dofLensFor(2.0f, 2.0f, 1)), Error);
}

}  // namespace
}  // namespace deepimage
