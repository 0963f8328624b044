#pragma once
// The linearized LFB (thesis section 3.4): zero the offset table, count each pixel's fragments
// in a first render pass, turn the counts into offsets with a parallel prefix sum, allocate
// exactly, then pack in a second pass where each fragment takes its slot from an increment of
// its pixel's offset (the thesis's atomicAdd; on the CPU a pixel belongs to one thread per
// pass, see CaptureSink.h, so a plain increment does). Afterwards offsets[p] marks the end of pixel
// p's list.
#include "lfb/LfbArray.h"
#include "lfb/LfbBase.h"

namespace deepimage::lfb {

class LinearizedLfb final : public LfbBase {
 public:
  explicit LinearizedLfb(const LfbOptions& options) : LfbBase(options) {}

  LfbLayout layout() const override { return LfbLayout::Linearized; }
  int passCount() const override { return 2; }
  bool passCountsOnly(int pass) const override { return pass == 0; }
  uint32_t count(size_t pixel) const override { return end(pixel) - begin(pixel); }
  void load(size_t pixel, std::vector<Fragment>& out) const override;
  uint32_t loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const override;
  uint64_t* keysInPlace(size_t pixel) override {
    return reinterpret_cast<uint64_t*>(mData.data() + begin(pixel));
  }
  uint64_t fragmentCount() const override { return mTotal; }
  LayoutSizes layoutSizes() const override;
  void capture(int pass, std::span<const PixelFragment> batch) override;
  void captureGeometry(int pass, std::span<const PixelFragment> batch,
                       std::span<const uint32_t> normals) override;
  void loadNormals(size_t pixel, std::vector<uint32_t>& out) const override;
  void countRuns(int pass, std::span<const PixelRun> runs) override;
  void finishCapture(LfbStats& stats) override;

  uint32_t begin(size_t pixel) const { return pixel ? mOffsets[pixel - 1] : 0; }
  uint32_t end(size_t pixel) const { return mOffsets[pixel]; }
  Fragment* data() { return mData.data(); }
  const Fragment* data() const { return mData.data(); }

 private:
  // capture and captureGeometry: one loop, the normals stored only where kNormals.
  template <bool kNormals>
  void store(std::span<const PixelFragment> batch, const uint32_t* normals);
  void zeroTables() override;
  void afterPass(int pass) override;
  const char* passName(int pass) const override {
    return pass == 0 ? "count render" : "main render";
  }

  LfbArray<uint32_t> mOffsets;
  LfbArray<Fragment> mData;
  LfbArray<uint32_t> mNormals;  // geometry capture: parallel to mData
  uint64_t mTotal = 0;
};

}  // namespace deepimage::lfb
