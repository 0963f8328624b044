#pragma once
// A plain array for LFB tables and fragment data: allocated without initialising (the LFB
// algorithms zero what they must, and that zeroing is a timed stage of its own), accessed
// atomically through std::atomic_ref where the algorithm needs it.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace deepimage::lfb {

template <class T>
class LfbArray {
 public:
  LfbArray() = default;
  explicit LfbArray(size_t size) { resize(size); }

  // Discards the contents; keeps the allocation when it is large enough.
  void resize(size_t size) {
    if (size > mCapacity) {
      mData.reset(allocate(std::max<size_t>(size, 1) * sizeof(T)));
      if (!mData) throw std::bad_alloc();
      mCapacity = size;
    }
    mSize = size;
  }
  void release() {
    mData.reset();
    mSize = mCapacity = 0;
  }

  void fill(T value) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, mSize, 1 << 16), [&](auto r) {
      std::fill(mData.get() + r.begin(), mData.get() + r.end(), value);
    });
  }

  size_t size() const { return mSize; }
  size_t capacity() const { return mCapacity; }
  T* data() { return mData.get(); }
  const T* data() const { return mData.get(); }
  T& operator[](size_t i) { return mData.get()[i]; }
  const T& operator[](size_t i) const { return mData.get()[i]; }
  std::atomic_ref<T> atomic(size_t i) { return std::atomic_ref<T>(mData.get()[i]); }

 private:
  // Large tables ask for transparent huge pages: a frame's LFB is written once, everywhere,
  // and faulting it in 4 KiB at a time measured as a tenth of a capture on a virtual machine.
  static T* allocate(size_t bytes) {
    constexpr size_t kHuge = size_t(2) << 20;
    if (bytes < 4 * kHuge) return static_cast<T*>(std::malloc(bytes));
    const size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
    void* p = std::aligned_alloc(kHuge, rounded);
#if defined(MADV_HUGEPAGE)
    if (p) madvise(p, rounded, MADV_HUGEPAGE);
#endif
    return static_cast<T*>(p);
  }

  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T, Free> mData;
  size_t mSize = 0;
  size_t mCapacity = 0;
};

}  // namespace deepimage::lfb
