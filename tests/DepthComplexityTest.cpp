// Depth-complexity statistics and pictures on counts with known answers.
#include <gtest/gtest.h>

#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"

namespace deepimage {
namespace {

TEST(DepthComplexity, SummaryAndHistogramOfKnownCounts) {
  const std::vector<uint32_t> counts{0, 1, 1, 3, 0, 7};
  const DepthComplexity dc = summarizeDepthComplexity(counts);
  EXPECT_EQ(dc.totalFragments, 12u);
  EXPECT_EQ(dc.peak, 7u);
  EXPECT_EQ(dc.coveredPixels, 4u);
  EXPECT_DOUBLE_EQ(dc.meanOverCovered, 3.0);
  const std::vector<uint64_t> h = depthHistogram(counts);
  ASSERT_EQ(h.size(), 8u);
  EXPECT_EQ(h[0], 2u);
  EXPECT_EQ(h[1], 2u);
  EXPECT_EQ(h[3], 1u);
  EXPECT_EQ(h[7], 1u);
  EXPECT_EQ(h[2] + h[4] + h[5] + h[6], 0u);
}

TEST(DepthComplexity, FalseColourIsBlackWhenEmptyAndRampsWithCount) {
  const std::vector<uint32_t> counts{0, 1, 5, 10, 20};
  const Image image = depthComplexityImage(counts, 5, 1, 10);
  EXPECT_EQ(image.pixels[0], glm::vec4(0, 0, 0, 1));
  // Deeper is redder, up to the scale; beyond it saturates to white.
  EXPECT_LT(image.pixels[1].r, image.pixels[2].r);
  EXPECT_LT(image.pixels[2].r, image.pixels[3].r);
  EXPECT_GT(image.pixels[1].b, image.pixels[3].b);
  EXPECT_EQ(image.pixels[4], glm::vec4(1.0f));
  EXPECT_THROW(depthComplexityImage(counts, 4, 1), Error);
}

}  // namespace
}  // namespace deepimage
