#include <gtest/gtest.h>

#include "deepimage/DeepImage.h"
#include "deepimage/Error.h"

namespace deepimage {
namespace {

TEST(DeepImage, KeyOrdersByDepthThenColour) {
  const Fragment a{0xffu, 1.0f}, b{0x01u, 2.0f}, c{0x02u, 2.0f};
  EXPECT_LT(a.key(), b.key());
  EXPECT_LT(b.key(), c.key());
  EXPECT_EQ(Fragment::fromKey(c.key()), c);
  // Positive floats order like their bit patterns, across exponents too.
  EXPECT_LT((Fragment{0, 0.999f}.key()), (Fragment{0, 1.0f}.key()));
  EXPECT_LT((Fragment{0, 1e-20f}.key()), (Fragment{0, 3e20f}.key()));
}

TEST(DeepImage, SortsEachPixelAndSummarisesDepthComplexity) {
  DeepImage img(3, 1, {0, 3, 3, 4}, {{1, 3.0f}, {2, 1.0f}, {3, 2.0f}, {4, 5.0f}});
  img.sortPixels();
  const auto p0 = img.pixel(0);
  EXPECT_EQ(p0[0].depth, 1.0f);
  EXPECT_EQ(p0[1].depth, 2.0f);
  EXPECT_EQ(p0[2].depth, 3.0f);
  const DepthComplexity dc = img.depthComplexity();
  EXPECT_EQ(dc.totalFragments, 4u);
  EXPECT_EQ(dc.peak, 3u);
  EXPECT_EQ(dc.coveredPixels, 2u);
  EXPECT_DOUBLE_EQ(dc.meanOverCovered, 2.0);
}

TEST(DeepImage, RejectsInconsistentOffsets) {
  EXPECT_THROW(DeepImage(2, 1, {0, 1}, {{0, 1.0f}}), Error);
  EXPECT_THROW(DeepImage(1, 1, {0, 2}, {{0, 1.0f}}), Error);
}

}  // namespace
}  // namespace deepimage
