#pragma once
// The canonical deep image: every pixel's fragments, packed like the linearized LFB
// (offsets[p] .. offsets[p + 1] index pixel p's fragments). Every LFB exports to it; files,
// statistics and tests read it. Order within a pixel is whatever the producer gave unless
// sortPixels() was called. Pixel p is (dataWindow.minX + p % width, dataWindow.minY + p / width)
// inside the display window, as an OpenEXR file places it; renders make both windows the
// image, (0,0)-(width-1,height-1).
#include <cstdint>
#include <span>
#include <vector>

#include "deepimage/Fragment.h"
#include "deepimage/PixelWindow.h"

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
  // Data window = display window = (0,0)-(width-1,height-1).
  DeepImage(int width, int height, std::vector<uint64_t> offsets, std::vector<Fragment> fragments);
  // The pixels of dataWindow (not empty), placed in displayWindow (any window, even disjoint).
  DeepImage(PixelWindow dataWindow, PixelWindow displayWindow, std::vector<uint64_t> offsets,
            std::vector<Fragment> fragments);

  const PixelWindow& dataWindow() const { return mDataWindow; }
  const PixelWindow& displayWindow() const { return mDisplayWindow; }

  int width() const { return mDataWindow.width(); }
  int height() const { return mDataWindow.height(); }
  size_t pixelCount() const { return size_t(width()) * size_t(height()); }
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
  // The same, with beside[i] (an array parallel to fragments(): a geometry capture's normals)
  // moved with fragments()[i]; equal keys order by their beside values.
  void sortPixels(std::span<uint32_t> beside);
  DepthComplexity depthComplexity() const;

 private:
  void checkOffsets() const;

  PixelWindow mDataWindow;
  PixelWindow mDisplayWindow;
  std::vector<uint64_t> mOffsets{0};
  std::vector<Fragment> mFragments;
};

}  // namespace deepimage
