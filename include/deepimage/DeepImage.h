#pragma once
// The canonical deep image: every pixel's fragments, packed like the linearized LFB
// (offsets[p] .. offsets[p + 1] index pixel p's fragments). Every LFB exports to it; files,
// statistics and tests read it. Order within a pixel is whatever the producer gave unless
// sortPixels() was called.
#include <cstdint>
#include <span>
#include <vector>

#include "deepimage/Fragment.h"

namespace deepimage {

struct DepthComplexity {
  uint64_t totalFragments = 0;
  uint32_t peak = 0;
  uint64_t coveredPixels = 0;
  double meanOverCovered = 0.0;
};

class DeepImage {
 public:
  DeepImage() = default;
  DeepImage(int width, int height, std::vector<uint64_t> offsets, std::vector<Fragment> fragments);

  int width() const { return mWidth; }
  int height() const { return mHeight; }
  size_t pixelCount() const { return size_t(mWidth) * size_t(mHeight); }
  uint64_t fragmentCount() const { return mFragments.size(); }

  std::span<const Fragment> pixel(size_t index) const {
    return {mFragments.data() + mOffsets[index], mFragments.data() + mOffsets[index + 1]};
  }
  std::span<Fragment> pixel(size_t index) {
    return {mFragments.data() + mOffsets[index], mFragments.data() + mOffsets[index + 1]};
  }
  uint32_t count(size_t index) const { return uint32_t(mOffsets[index + 1] - mOffsets[index]); }

  const std::vector<uint64_t>& offsets() const { return mOffsets; }
  const std::vector<Fragment>& fragments() const { return mFragments; }

  // Sorts every pixel front to back by Fragment::key (the reference total order).
  void sortPixels();
  DepthComplexity depthComplexity() const;

 private:
  int mWidth = 0;
  int mHeight = 0;
  std::vector<uint64_t> mOffsets{0};
  std::vector<Fragment> mFragments;
};

}  // namespace deepimage
