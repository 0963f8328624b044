// Texture: the mip chain's sizes and box-filtered values, and GL_LINEAR_MIPMAP_LINEAR sampling
// with GL_REPEAT checked against values worked out by hand. Texels are sRGB codes: levels
// average and samples filter their linear values (d(code) below), as GL's sRGB textures do.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "deepimage/Error.h"
#include "deepimage/Srgb.h"
#include "deepimage/Texture.h"

namespace deepimage {
namespace {

constexpr float kEps = 1e-5f;

// A w x h texture whose red channel is given row by row (top row first); green = 255 - red,
// blue = 7, alpha = 255.
Texture redTexture(int w, int h, const std::vector<int>& red) {
  std::vector<uint8_t> rgba;
  for (int r : red) {
    rgba.push_back(static_cast<uint8_t>(r));
    rgba.push_back(static_cast<uint8_t>(255 - r));
    rgba.push_back(7);
    rgba.push_back(255);
  }
  EXPECT_EQ(rgba.size(), static_cast<size_t>(w * h * 4));
  return Texture("test", w, h, std::move(rgba));
}

// A code's linear value.
float d(int code) {
  return kSrgbDecode[code];
}

// The code of a level texel averaged from (weight, code) taps, summed as the box filter sums.
int mean(const std::vector<std::pair<double, int>>& taps) {
  float sum = 0.0f;
  for (auto [w, code] : taps) sum += float(w) * d(code);
  return int(encodeSrgb8(sum));
}

int red(const MipLevel& level, int x, int y) {
  return level.rgba[(static_cast<size_t>(y) * level.width + x) * 4];
}

// The texture coordinate of texel (x, y)'s centre, y counted from the top row as stored.
glm::vec2 centreOf(const Texture& t, int x, int y, int level = 0) {
  const MipLevel& l = t.levels()[level];
  return {(x + 0.5f) / l.width, 1.0f - (y + 0.5f) / l.height};
}

TEST(TextureTest, MipChainGoesDownToOneByOne) {
  const auto sizes = [](int w, int h) {
    Texture t("t", w, h, std::vector<uint8_t>(static_cast<size_t>(w * h * 4), 200));
    std::vector<std::pair<int, int>> out;
    for (const MipLevel& l : t.levels()) {
      EXPECT_EQ(l.rgba.size(), static_cast<size_t>(l.width * l.height * 4));
      out.emplace_back(l.width, l.height);
    }
    return out;
  };
  using Sizes = std::vector<std::pair<int, int>>;
  EXPECT_EQ(sizes(8, 4), (Sizes{{8, 4}, {4, 2}, {2, 1}, {1, 1}}));
  EXPECT_EQ(sizes(5, 3), (Sizes{{5, 3}, {2, 1}, {1, 1}}));
  EXPECT_EQ(sizes(7, 1), (Sizes{{7, 1}, {3, 1}, {1, 1}}));
  EXPECT_EQ(sizes(1, 6), (Sizes{{1, 6}, {1, 3}, {1, 1}}));
  EXPECT_EQ(sizes(1, 1), (Sizes{{1, 1}}));
  Texture t("t", 640, 480, std::vector<uint8_t>(640 * 480 * 4, 1));
  EXPECT_EQ(t.levels().size(), 10u);  // 640 -> 320 -> ... -> 1 (floor halving)
  EXPECT_EQ(t.width(), 640);
  EXPECT_EQ(t.height(), 480);
  EXPECT_EQ(t.name(), "t");
}

TEST(TextureTest, BoxFilterAveragesTwoByTwoBlocks) {
  // 4x2: blocks (10, 20, 30, 40) and (100, 100, 200, 200), averaged in linear light.
  Texture t = redTexture(4, 2, {10, 20, 100, 100, 30, 40, 200, 200});
  ASSERT_EQ(t.levels().size(), 3u);
  const MipLevel& l1 = t.levels()[1];
  const int a = mean({{0.25, 10}, {0.25, 20}, {0.25, 30}, {0.25, 40}});
  const int b = mean({{0.25, 100}, {0.25, 100}, {0.25, 200}, {0.25, 200}});
  EXPECT_EQ(red(l1, 0, 0), a);
  EXPECT_EQ(red(l1, 1, 0), b);
  EXPECT_GT(b, 150);  // above the codes' mean: linear light weighs the bright texels more
  EXPECT_EQ(l1.rgba[1], mean({{0.25, 245}, {0.25, 235}, {0.25, 225}, {0.25, 215}}));
  EXPECT_EQ(l1.rgba[2], 7);
  EXPECT_EQ(l1.rgba[3], 255);
  const MipLevel& l2 = t.levels()[2];
  EXPECT_EQ(red(l2, 0, 0), mean({{0.5, a}, {0.5, b}}));
}

TEST(TextureTest, OddSizesWeighEveryTexelByItsCoverage) {
  // 3 -> 1: each texel covers a third of the result.
  Texture three = redTexture(3, 1, {0, 90, 180});
  EXPECT_EQ(red(three.levels()[1], 0, 0), mean({{1.0 / 3, 0}, {1.0 / 3, 90}, {1.0 / 3, 180}}));
  // 5 -> 2: footprints [0, 2.5) and [2.5, 5): weights 0.4, 0.4, 0.2 | 0.2, 0.4, 0.4.
  Texture five = redTexture(5, 1, {10, 20, 30, 40, 50});
  ASSERT_EQ(five.levels()[1].width, 2);
  const int a = mean({{0.4, 10}, {0.4, 20}, {0.2, 30}});
  const int b = mean({{0.2, 30}, {0.4, 40}, {0.4, 50}});
  EXPECT_EQ(red(five.levels()[1], 0, 0), a);
  EXPECT_EQ(red(five.levels()[1], 1, 0), b);
  EXPECT_EQ(red(five.levels()[2], 0, 0), mean({{0.5, a}, {0.5, b}}));
}

TEST(TextureTest, RecordsWhetherAnyTexelIsTranslucent) {
  EXPECT_FALSE(redTexture(2, 2, {1, 2, 3, 4}).hasAlpha());
  std::vector<uint8_t> rgba(2 * 2 * 4, 255);
  rgba[7] = 254;
  EXPECT_TRUE(Texture("a", 2, 2, rgba).hasAlpha());
}

TEST(TextureTest, RejectsInconsistentSizes) {
  EXPECT_THROW(Texture("bad", 2, 2, std::vector<uint8_t>(15)), Error);
  EXPECT_THROW(Texture("bad", 0, 2, {}), Error);
}

TEST(TextureTest, TexelCentresReturnTheTexel) {
  // Rows stored top to bottom: v = 0 is the bottom row (OpenGL and OBJ convention).
  Texture t = redTexture(4, 2, {10, 20, 30, 40, 50, 60, 70, 80});
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 4; ++x) {
      const glm::vec4 c = t.sample(centreOf(t, x, y), 0.0f);
      EXPECT_NEAR(c.r, d(10 * (y * 4 + x + 1)), kEps) << x << "," << y;
      EXPECT_NEAR(c.b, d(7), kEps);
      EXPECT_NEAR(c.a, 1.0f, kEps);
    }
  }
  // The bottom-left texel is the first of the last stored row.
  EXPECT_NEAR(t.sample({0.125f, 0.25f}, 0.0f).r, d(50), kEps);
  EXPECT_NEAR(t.sample({0.125f, 0.75f}, 0.0f).r, d(10), kEps);
}

TEST(TextureTest, BilinearBetweenCentres) {
  Texture t = redTexture(4, 2, {10, 20, 30, 40, 50, 60, 70, 80});
  // Halfway between the centres of (0, 0) and (1, 0): u = 0.25, v = 0.75.
  EXPECT_NEAR(t.sample({0.25f, 0.75f}, 0.0f).r, 0.5f * (d(10) + d(20)), kEps);
  // A quarter of the way from (1, 0) to (2, 0).
  EXPECT_NEAR(t.sample({0.375f + 0.0625f, 0.75f}, 0.0f).r, 0.75f * d(20) + 0.25f * d(30), kEps);
  // The middle of the 2x2 block (1..2, 0..1): mean of 20, 30, 60, 70.
  EXPECT_NEAR(t.sample({0.5f, 0.5f}, 0.0f).r, 0.25f * (d(20) + d(30) + d(60) + d(70)), kEps);
  // Weights (fx, fy) = (0.25, 0.75) in the block (0..1, 0..1): rows top 10, 20 and bottom 50, 60.
  const glm::vec2 uv(0.125f + 0.25f * 0.25f, 0.75f - 0.75f * 0.5f);
  const float expected =
      0.25f * (0.75f * d(10) + 0.25f * d(20)) + 0.75f * (0.75f * d(50) + 0.25f * d(60));
  EXPECT_NEAR(t.sample(uv, 0.0f).r, expected, kEps);
}

TEST(TextureTest, RepeatWrapsBothAxes) {
  Texture t = redTexture(4, 2, {10, 20, 30, 40, 50, 60, 70, 80});
  // u = 0 lies halfway between the last and the first texel of a row.
  EXPECT_NEAR(t.sample({0.0f, 0.75f}, 0.0f).r, 0.5f * (d(40) + d(10)), kEps);
  EXPECT_NEAR(t.sample({1.0f, 0.75f}, 0.0f).r, 0.5f * (d(40) + d(10)), kEps);
  // Whole periods in either direction change nothing.
  for (float shift : {-3.0f, -1.0f, 1.0f, 2.0f, 17.0f}) {
    const glm::vec2 uv(0.3f, 0.6f);
    const glm::vec4 a = t.sample(uv, 0.0f);
    const glm::vec4 b = t.sample(uv + glm::vec2(shift, -shift), 0.0f);
    EXPECT_NEAR(a.r, b.r, 1e-4f) << shift;
    EXPECT_NEAR(a.g, b.g, 1e-4f) << shift;
  }
  // v = 0 (and v = 1) lies halfway between the bottom row and the top row.
  EXPECT_NEAR(t.sample({0.125f, 0.0f}, 0.0f).r, 0.5f * (d(50) + d(10)), kEps);
  EXPECT_NEAR(t.sample({0.125f, 1.0f}, 0.0f).r, 0.5f * (d(50) + d(10)), kEps);
  EXPECT_NEAR(t.sample({-0.875f, 0.75f}, 0.0f).r, d(10), kEps);
}

TEST(TextureTest, LodSelectsAndBlendsLevels) {
  // 2x2 -> 1x1: level 0 texels 0, 100, 200, 40.
  Texture t = redTexture(2, 2, {0, 100, 200, 40});
  ASSERT_EQ(t.levels().size(), 2u);
  const int top = mean({{0.25, 0}, {0.25, 100}, {0.25, 200}, {0.25, 40}});
  ASSERT_EQ(red(t.levels()[1], 0, 0), top);
  const glm::vec2 topLeft = centreOf(t, 0, 0);
  EXPECT_NEAR(t.sample(topLeft, 0.0f).r, 0.0f, kEps);
  EXPECT_NEAR(t.sample(topLeft, 1.0f).r, d(top), kEps);
  EXPECT_NEAR(t.sample(topLeft, 0.25f).r, 0.25f * d(top), kEps);
  EXPECT_NEAR(t.sample(topLeft, 0.5f).r, 0.5f * d(top), kEps);
  // Clamped to the chain.
  EXPECT_NEAR(t.sample(topLeft, -4.0f).r, 0.0f, kEps);
  EXPECT_NEAR(t.sample(topLeft, 9.0f).r, d(top), kEps);
  EXPECT_NEAR(t.sample(topLeft, std::numeric_limits<float>::quiet_NaN()).r, 0.0f, kEps);
  // A blend of the bilinear results of two levels of a bigger texture.
  Texture big = redTexture(4, 2, {10, 20, 30, 40, 50, 60, 70, 80});
  const glm::vec2 uv(0.3f, 0.4f);
  const glm::vec4 l1 = big.sample(uv, 1.0f);
  const glm::vec4 l2 = big.sample(uv, 2.0f);
  const glm::vec4 mid = big.sample(uv, 1.7f);
  EXPECT_NEAR(mid.r, l1.r + 0.7f * (l2.r - l1.r), 1e-5f);
}

TEST(TextureTest, NonFiniteCoordinatesAreSafe) {
  Texture t = redTexture(2, 1, {0, 255});
  const float inf = std::numeric_limits<float>::infinity();
  const glm::vec4 c = t.sample({inf, -inf}, 0.0f);
  EXPECT_TRUE(std::isfinite(c.r));
  EXPECT_TRUE(std::isfinite(t.sample({1e30f, -1e30f}, 0.3f).r));
}

TEST(TextureTest, EmptyTextureSamplesWhite) {
  Texture t;
  EXPECT_EQ(t.width(), 0);
  EXPECT_EQ(t.sample({0.5f, 0.5f}, 0.0f), glm::vec4(1.0f));
}

}  // namespace
}  // namespace deepimage
