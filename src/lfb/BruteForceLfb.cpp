#include "lfb/BruteForceLfb.h"

#include <cstring>

#include "deepimage/Error.h"
#include "lfb/LayoutMemory.h"

namespace deepimage::lfb {

BruteForceLfb::BruteForceLfb(const LfbOptions& options)
    : LfbBase(options), mLayers(options.bruteForceLayers) {
  if (mLayers == 0 || mLayers > 4096)
    throw Error("brute force LFB layers must be between 1 and 4096, not " +
                std::to_string(mLayers));
}

void BruteForceLfb::zeroTables() {
  const size_t pixels = pixelCount();
  checkBudget(layoutBytes({.layout = layout(),
                           .pixels = pixels,
                           .layers = mLayers,
                           .normalSlots = mGeometry ? pixels * mLayers : 0},
                          MemorySide::Cpu),
              std::to_string(mLayers) + " layers of " + std::to_string(pixels) + " pixels");
  mCounts.resize(pixels);
  mData.resize(pixels * mLayers);
  if (mGeometry) mNormals.resize(pixels * mLayers);
  mCounts.fill(0);
  mStored = 0;
}

void BruteForceLfb::capture(int, std::span<const PixelFragment> batch) {
  store<false>(batch, nullptr);
}

// capture() with each fragment's normal kept in the same slot of mNormals.
void BruteForceLfb::captureGeometry(int, std::span<const PixelFragment> batch,
                                    std::span<const uint32_t> normals) {
  store<true>(batch, normals.data());
}

template <bool kNormals>
void BruteForceLfb::store(std::span<const PixelFragment> batch, const uint32_t* normals) {
  for (size_t k = 0; k < batch.size(); ++k) {
    const PixelFragment& pf = batch[k];
    // A pixel belongs to one thread per pass (CaptureSink.h): no atomic needed.
    const uint32_t slot = mCounts[pf.pixel]++;
    const size_t base = size_t(pf.pixel) * mLayers;
    Fragment* layers = mData.data() + base;
    uint32_t at = slot;
    if (slot >= mLayers) {
      // Full: keep the nearest. For the same reason this read-modify-write of the pixel's
      // layers cannot race (a GPU version would take a per-pixel lock here).
      at = 0;
      for (uint32_t i = 1; i < mLayers; ++i)
        if (layers[i].key() > layers[at].key()) at = i;
      if (!(pf.fragment.key() < layers[at].key())) continue;
    }
    layers[at] = pf.fragment;
    if constexpr (kNormals) mNormals[base + at] = normals[k];
  }
}

void BruteForceLfb::loadNormals(size_t pixel, std::vector<uint32_t>& out) const {
  const uint32_t* n = mNormals.data() + pixel * mLayers;
  out.insert(out.end(), n, n + count(pixel));
}

void BruteForceLfb::finishCapture(LfbStats& stats) {
  uint64_t stored = 0, dropped = 0, droppedPixels = 0;
  for (size_t p = 0; p < pixelCount(); ++p) {
    const uint32_t n = mCounts[p];
    stored += std::min(n, mLayers);
    if (n > mLayers) {
      dropped += n - mLayers;
      ++droppedPixels;
    }
  }
  mStored = stored;
  stats.fragments = stored;
  stats.droppedFragments = dropped;
  stats.droppedPixels = droppedPixels;
  stats.allocatedFragments = uint64_t(pixelCount()) * mLayers;
}

void BruteForceLfb::load(size_t pixel, std::vector<Fragment>& out) const {
  const Fragment* f = pixelData(pixel);
  out.insert(out.end(), f, f + count(pixel));
}

LayoutSizes BruteForceLfb::layoutSizes() const {
  return {.layout = layout(),
          .pixels = pixelCount(),
          .stored = mStored,
          .layers = mLayers,
          .normalSlots = mGeometry ? pixelCount() * mLayers : 0};
}

uint32_t BruteForceLfb::loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const {
  const uint32_t n = count(pixel);
  std::memcpy(out, pixelData(pixel), sizeof(uint64_t) * std::min(n, capacity));
  return n;
}

}  // namespace deepimage::lfb
