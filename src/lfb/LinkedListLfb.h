#pragma once
// Per-pixel linked lists (thesis section 3.3, [YHGT10]): one global atomic counter allocates
// nodes, an atomic exchange on the pixel's head pointer links each new node in front, and the
// next pointers live in their own array beside the fragment data.
#include "lfb/LfbArray.h"
#include "lfb/LfbBase.h"

namespace deepimage::lfb {

class LinkedListLfb final : public LfbBase {
 public:
  static constexpr uint32_t kNull = UINT32_MAX;

  explicit LinkedListLfb(const LfbOptions& options) : LfbBase(options) {}

  LfbLayout layout() const override { return LfbLayout::LinkedLists; }
  uint32_t count(size_t pixel) const override;
  void load(size_t pixel, std::vector<Fragment>& out) const override;
  uint32_t loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const override;
  uint64_t fragmentCount() const override { return mUsed; }
  LayoutSizes layoutSizes() const override;
  void capture(int pass, std::span<const PixelFragment> batch) override;
  void captureGeometry(int pass, std::span<const PixelFragment> batch,
                       std::span<const uint32_t> normals) override;
  void loadNormals(size_t pixel, std::vector<uint32_t>& out) const override;
  bool needsRerender() override;
  void finishCapture(LfbStats& stats) override;

  uint32_t head(size_t pixel) const { return mHeads[pixel]; }
  uint32_t next(uint32_t node) const { return mNext[node]; }
  const Fragment& fragment(uint32_t node) const { return mData[node]; }
  Fragment* data() { return mData.data(); }

 private:
  // capture and captureGeometry: one loop, the normals stored only where kNormals.
  template <bool kNormals>
  void store(std::span<const PixelFragment> batch, const uint32_t* normals);
  void zeroTables() override;
  void allocate(uint64_t nodes);

  LfbArray<uint32_t> mHeads;
  LfbArray<uint32_t> mNext;
  LfbArray<Fragment> mData;
  LfbArray<uint32_t> mNormals;  // geometry capture: parallel to mData
  std::atomic<uint64_t> mCounter{0};
  uint64_t mCapacity = 0;
  uint64_t mUsed = 0;
};

}  // namespace deepimage::lfb
