// LDR-FLIP against values worked out by hand from the paper's definitions (Andersson et al.
// 2020): the colour pipeline's CIELAB, Hunt and HyAB values for known colours, the compression's
// two ends, flat fields (where the filters change nothing), and the feature pipeline's edges.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "CliRunner.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "util/Flip.h"

namespace deepimage {
namespace {

// CIELAB of the sRGB primaries (D65), as published for the sRGB colour space.
TEST(Flip, HuntAdjustedLabOfKnownColours) {
  const glm::dvec3 white = util::huntLab({1, 1, 1});
  EXPECT_NEAR(white.x, 100.0, 1e-6);
  EXPECT_NEAR(white.y, 0.0, 1e-6);
  EXPECT_NEAR(white.z, 0.0, 1e-6);
  // green: L* 87.7347, a* -86.1827, b* 83.1793; Hunt: a and b times L / 100
  const glm::dvec3 green = util::huntLab({0, 1, 0});
  EXPECT_NEAR(green.x, 87.7347, 2e-3);
  EXPECT_NEAR(green.y, -86.1827 * 0.877347, 2e-2);
  EXPECT_NEAR(green.z, 83.1793 * 0.877347, 2e-2);
  // blue: L* 32.2970, a* 79.1875, b* -107.8602
  const glm::dvec3 blue = util::huntLab({0, 0, 1});
  EXPECT_NEAR(blue.x, 32.2970, 2e-3);
  EXPECT_NEAR(blue.y, 79.1875 * 0.322970, 2e-2);
  EXPECT_NEAR(blue.z, -107.8602 * 0.322970, 2e-2);
  // HyAB(green, blue) = 55.438 + sqrt(101.187^2 + 107.813^2) = 203.297
  EXPECT_NEAR(util::hyab(green, blue), 203.297, 0.01);
}

// The compression: green against blue is the largest error (1); black against white is
// HyAB 100, 100^0.7 = 25.119, above p_c c_max = 0.4 * 203.297^0.7 = 16.510, so
// 0.95 + (25.119 - 16.510) / (41.275 - 16.510) * 0.05 = 0.96738. Two greys of linear 0.2 and
// 0.25 differ by L* 57.076 - 51.837 = 5.239 only: 0.95 / 16.510 * 5.239^0.7 = 0.18340.
TEST(Flip, ColourErrorsOfKnownPairs) {
  EXPECT_NEAR(util::flipColorError({0, 1, 0}, {0, 0, 1}), 1.0, 1e-12);
  EXPECT_NEAR(util::flipColorError({0, 0, 0}, {1, 1, 1}), 0.96738, 2e-5);
  EXPECT_NEAR(util::flipColorError({0.2, 0.2, 0.2}, {0.25, 0.25, 0.25}), 0.18340, 5e-5);
  EXPECT_EQ(util::flipColorError({0.3, 0.6, 0.1}, {0.3, 0.6, 0.1}), 0.0);
}

Image flat(int w, int h, glm::vec3 c) {
  return Image(w, h, glm::vec4(c, 1.0f));
}

// A flat field: the CSF filters keep a constant (their weights sum to 1, borders repeat) and
// the feature detectors see nothing, so every pixel's FLIP is the colour error of the pair.
TEST(Flip, FlatFieldsGiveTheColourPipelineValue) {
  const std::vector<float> map =
      util::flipErrorMap(flat(40, 30, glm::vec3(0.0f)), flat(40, 30, glm::vec3(1.0f)));
  for (float e : map) EXPECT_NEAR(e, 0.96738f, 1e-4f);
  EXPECT_NEAR(util::meanFlip(flat(24, 24, {0.2f, 0.2f, 0.2f}), flat(24, 24, {0.25f, 0.25f, 0.25f})),
              util::flipColorError({0.2, 0.2, 0.2}, {0.25, 0.25, 0.25}), 1e-5);
}

Image pattern(int w, int h, float shift) {
  Image image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float u = float(x) + shift, v = float(y);
      image.at(x, y) = glm::vec4(0.5f + 0.4f * std::sin(0.4f * u), 0.5f + 0.3f * std::cos(0.3f * v),
                                 float((x / 5 + y / 7) % 2), 1.0f);
    }
  return image;
}

TEST(Flip, IdenticalImagesGiveZeroAndOrderDoesNotMatter) {
  const Image a = pattern(48, 32, 0.0f), b = pattern(48, 32, 1.0f);
  EXPECT_EQ(util::meanFlip(a, a), 0.0);
  const double ab = util::meanFlip(a, b), ba = util::meanFlip(b, a);
  EXPECT_GT(ab, 0.01);
  EXPECT_NEAR(ab, ba, 1e-12);  // HyAB and the feature difference are both symmetric
  EXPECT_THROW(util::meanFlip(a, pattern(40, 32, 0.0f)), Error);
}

// An edge the reference lacks: on a grey field, the test image steps from 0.45 to 0.55 at
// x = 32. The feature pipeline only ever raises the colour error (e_c^(1 - e_f) >= e_c); far
// from the step it adds nothing, at the step (where the CSF blur hides most of the colour
// difference) the edge detector's response raises it clearly.
TEST(Flip, AnEdgeTheReferenceLacksRaisesTheError) {
  const int w = 64, h = 16;
  const Image reference = flat(w, h, glm::vec3(0.5f));
  Image test = flat(w, h, glm::vec3(0.45f));
  for (int y = 0; y < h; ++y)
    for (int x = w / 2; x < w; ++x) test.at(x, y) = glm::vec4(glm::vec3(0.55f), 1.0f);
  std::vector<float> colour;
  const std::vector<float> map = util::flipErrorMap(reference, test, {}, &colour);
  for (size_t i = 0; i < map.size(); ++i) EXPECT_GE(map[i], colour[i]);
  const size_t farLeft = size_t(8 * w + 2), atEdge = size_t(8 * w + w / 2);
  EXPECT_NEAR(map[farLeft], util::flipColorError({0.5, 0.5, 0.5}, {0.45, 0.45, 0.45}), 1e-4);
  EXPECT_NEAR(map[farLeft], colour[farLeft], 1e-6);
  EXPECT_GT(map[atEdge], 1.5f * colour[atEdge]);
  EXPECT_LE(map[atEdge], 1.0f);
}

TEST(Flip, TheDefaultViewingConditionsAreThePapers) {
  // 0.7 m from a 0.7 m wide monitor of 3840 pixels
  EXPECT_NEAR(util::FlipOptions{}.pixelsPerDegree, 0.7 * 3840.0 / 0.7 * std::numbers::pi / 180.0,
              1e-3);
}

TEST(Flip, CompareReportsFlip) {
  const auto dir = test::freshCliDir("Flip", "compare");
  const std::string a = (dir / "a.exr").string(), b = (dir / "b.exr").string();
  writeImage(a, flat(32, 32, glm::vec3(0.0f)));
  writeImage(b, flat(32, 32, glm::vec3(1.0f)));
  const auto r = test::runCli("compare " + a + " " + b + " --metric flip");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NEAR(std::stod(r.output), 0.96738, 1e-4) << r.output;
  const auto all = test::runCli("compare " + a + " " + a);
  EXPECT_NE(all.output.find("flip        0.000000"), std::string::npos) << all.output;
}

}  // namespace
}  // namespace deepimage
