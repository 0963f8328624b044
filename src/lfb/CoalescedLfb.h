#pragma once
// The coalesced linearized LFB (thesis section 6.4): pixels addressed in raster-pattern tiles,
// and the lists of each block of 32 pixels interleaved (fragment i of all 32 pixels adjacent),
// each list padded to the longest in its block. One offset per block, from a max-reduction of
// the block's counts and a prefix scan over blocks (Algorithm 3); fragment i of the pixel with
// tiled index q lives at 32 * blockOffset[q / 32] + q % 32 + 32 * i (Algorithm 2).
#include "lfb/LfbArray.h"
#include "lfb/LfbBase.h"
#include "lfb/TilesIndex.h"

namespace deepimage::lfb {

class CoalescedLfb final : public LfbBase {
 public:
  explicit CoalescedLfb(const LfbOptions& options) : LfbBase(options), mViewport(0, 0) {}

  LfbLayout layout() const override { return LfbLayout::Coalesced; }
  int passCount() const override { return 2; }
  bool passCountsOnly(int pass) const override { return pass == 0; }
  uint32_t count(size_t pixel) const override { return mCounts[tiled(pixel)]; }
  void load(size_t pixel, std::vector<Fragment>& out) const override;
  uint32_t loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const override;
  uint64_t fragmentCount() const override { return mTotal; }
  LayoutSizes layoutSizes() const override;
  void capture(int pass, std::span<const PixelFragment> batch) override;
  void captureGeometry(int pass, std::span<const PixelFragment> batch,
                       std::span<const uint32_t> normals) override;
  void loadNormals(size_t pixel, std::vector<uint32_t>& out) const override;
  void countRuns(int pass, std::span<const PixelRun> runs) override;
  void finishCapture(LfbStats& stats) override;

  uint32_t tiled(size_t pixel) const {
    return tilesIndex(mViewport, uint32_t(pixel % size_t(mWidth)),
                      uint32_t(pixel / size_t(mWidth)));
  }
  // Index of fragment 0 of the pixel with tiled index q; fragment i is kBlockPixels further.
  uint64_t base(uint32_t q) const {
    return uint64_t(mBlockOffsets[q / kBlockPixels]) * kBlockPixels + q % kBlockPixels;
  }
  uint32_t tiledCount(uint32_t q) const { return mCounts[q]; }
  const Fragment* data() const { return mData.data(); }
  Fragment* data() { return mData.data(); }

 private:
  // capture and captureGeometry: one loop, the normals stored only where kNormals.
  template <bool kNormals>
  void store(int pass, std::span<const PixelFragment> batch, const uint32_t* normals);
  void zeroTables() override;
  void afterPass(int pass) override;
  const char* passName(int pass) const override {
    return pass == 0 ? "count render" : "main render";
  }

  TiledViewport mViewport;
  LfbArray<uint32_t> mCounts;        // per tiled index; padded pixels stay 0
  LfbArray<uint32_t> mBlockOffsets;  // in units of 32 slots
  LfbArray<Fragment> mData;
  LfbArray<uint32_t> mNormals;  // geometry capture: parallel to mData
  uint64_t mTotal = 0;
  uint64_t mSlots = 0;  // fragments + padding
};

}  // namespace deepimage::lfb
