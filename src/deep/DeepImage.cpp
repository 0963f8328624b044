#include "deepimage/DeepImage.h"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "deepimage/DepthComplexity.h"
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
  return summarizeDepthComplexity(pixelCounts(*this));
}

}  // namespace deepimage
