#pragma once
// Brute force LFB (thesis section 3.1): a 3D array of a fixed number of layers per pixel and a
// per-pixel atomic counter. Fragments past the last layer are counted and dropped, keeping the
// nearest: the farthest stored fragment is replaced when a nearer one arrives.
#include "lfb/LfbArray.h"
#include "lfb/LfbBase.h"

namespace deepimage::lfb {

class BruteForceLfb final : public LfbBase {
 public:
  explicit BruteForceLfb(const LfbOptions& options);

  LfbLayout layout() const override { return LfbLayout::BruteForce; }
  uint32_t count(size_t pixel) const override { return std::min(mCounts[pixel], mLayers); }
  void load(size_t pixel, std::vector<Fragment>& out) const override;
  uint32_t loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const override;
  uint64_t* keysInPlace(size_t pixel) override {
    return reinterpret_cast<uint64_t*>(mData.data() + pixel * mLayers);
  }
  uint64_t fragmentCount() const override { return mStored; }
  LayoutSizes layoutSizes() const override;
  void capture(int pass, std::span<const PixelFragment> batch) override;
  void captureGeometry(int pass, std::span<const PixelFragment> batch,
                       std::span<const uint32_t> normals) override;
  void loadNormals(size_t pixel, std::vector<uint32_t>& out) const override;
  void finishCapture(LfbStats& stats) override;

  uint32_t layers() const { return mLayers; }
  const Fragment* pixelData(size_t pixel) const { return mData.data() + pixel * mLayers; }

 private:
  // capture and captureGeometry: one loop, the normals stored only where kNormals.
  template <bool kNormals>
  void store(std::span<const PixelFragment> batch, const uint32_t* normals);
  void zeroTables() override;

  uint32_t mLayers;
  LfbArray<uint32_t> mCounts;   // fragments that arrived, including dropped ones
  LfbArray<Fragment> mData;     // pixel-major: a pixel's layers are adjacent for the CPU's cache
  LfbArray<uint32_t> mNormals;  // geometry capture: parallel to mData
  uint64_t mStored = 0;
};

}  // namespace deepimage::lfb
