#pragma once
// Linked pages (thesis section 3.2, after Crassin [Cra10]): list nodes hold a page of 4 to 6
// fragments, so the global counter is touched once a page instead of once a fragment. A
// per-pixel count gives the slot within the current page and a per-pixel semaphore decides
// which writer allocates the next page.
#include "lfb/LfbArray.h"
#include "lfb/LfbBase.h"

namespace deepimage::lfb {

class LinkedPagesLfb final : public LfbBase {
 public:
  static constexpr uint32_t kNull = UINT32_MAX;

  explicit LinkedPagesLfb(const LfbOptions& options);

  LfbLayout layout() const override { return LfbLayout::LinkedPages; }
  uint32_t count(size_t pixel) const override { return mCounts[pixel]; }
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

  uint32_t pageSize() const { return mPageSize; }
  uint32_t head(size_t pixel) const { return mHeads[pixel]; }
  uint32_t nextPage(uint32_t page) const { return mNext[page]; }
  const Fragment* page(uint32_t p) const { return mData.data() + size_t(p) * mPageSize; }
  Fragment* page(uint32_t p) { return mData.data() + size_t(p) * mPageSize; }

 private:
  template <bool kNormals>
  void store(std::span<const PixelFragment> batch, const uint32_t* normals);
  void zeroTables() override;
  void allocate(uint64_t pages);

  uint32_t mPageSize;
  LfbArray<uint32_t> mHeads;
  LfbArray<uint32_t> mCounts;
  LfbArray<uint32_t> mSemaphores;
  LfbArray<uint32_t> mNext;
  LfbArray<Fragment> mData;
  LfbArray<uint32_t> mNormals;  // geometry capture: parallel to mData
  std::atomic<uint64_t> mPageCounter{0};
  uint64_t mCapacityPages = 0;
  uint64_t mUsed = 0;
};

}  // namespace deepimage::lfb
