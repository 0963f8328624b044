#include "deepimage/DeepImage.h"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "deepimage/Error.h"

namespace deepimage {

DeepImage::DeepImage(int width, int height, std::vector<uint64_t> offsets,
                     std::vector<Fragment> fragments)
    : mWidth(width),
      mHeight(height),
      mOffsets(std::move(offsets)),
      mFragments(std::move(fragments)) {
  if (width < 0 || height < 0 || mOffsets.size() != pixelCount() + 1 || mOffsets.front() != 0 ||
      mOffsets.back() != mFragments.size())
    throw Error("DeepImage: offsets do not match the size and fragment count");
}

void DeepImage::sortPixels() {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixelCount(), 4096), [&](auto range) {
    for (size_t p = range.begin(); p != range.end(); ++p) {
      auto list = pixel(p);
      std::sort(list.begin(), list.end(),
                [](const Fragment& a, const Fragment& b) { return a.key() < b.key(); });
    }
  });
}

DepthComplexity DeepImage::depthComplexity() const {
  DepthComplexity dc;
  dc.totalFragments = mFragments.size();
  for (size_t p = 0; p < pixelCount(); ++p) {
    const uint32_t n = count(p);
    dc.peak = std::max(dc.peak, n);
    dc.coveredPixels += n > 0;
  }
  dc.meanOverCovered =
      dc.coveredPixels ? double(dc.totalFragments) / double(dc.coveredPixels) : 0.0;
  return dc;
}

}  // namespace deepimage
