// Register block sort (thesis section 5.3): run-time ISA dispatch, and the scalar path, which is
// the thesis's own RS (listing 5.5) per block, merged branch-free like mergeSort.
#include "sort/BlockSort.h"

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "sort/BlockSortIsa.h"
#include "sort/RegisterSort.h"
#include "sort/ScalarSorts.h"

namespace deepimage::sort {

static_assert(kBlock == detail::kBlockKeys);

namespace detail {

void blockSortScalar(uint64_t* keys, int n) {
  for (int s = 0; s < n; s += kBlock)
    registerSort<kBlock>(keys + s, n - s < kBlock ? n - s : kBlock);
}

void blockMergeSortScalar(uint64_t* keys, int n, uint64_t* scratch) {
  blockSortScalar(keys, n);
  uint64_t* src = keys;
  uint64_t* dst = scratch;
  for (int width = kBlock; width < n; width *= 2) {
    for (int lo = 0; lo < n; lo += 2 * width) {
      const int mid = lo + width < n ? lo + width : n;
      const int hi = lo + 2 * width < n ? lo + 2 * width : n;
      mergeRuns(src + lo, mid - lo, src + mid, hi - mid, dst + lo);
    }
    std::swap(src, dst);
  }
  if (src != keys) std::memcpy(keys, src, sizeof(uint64_t) * size_t(n));
}

}  // namespace detail

namespace {

constexpr Isa kAllIsas[] = {Isa::Scalar, Isa::Avx2, Isa::Avx512};

struct Kernels {
  detail::BlockSortFn blockSort;
  detail::BlockMergeSortFn blockMergeSort;
};

Kernels kernelsFor(Isa isa) {
  switch (isa) {
#if DEEPIMAGE_SORT_X86
    case Isa::Avx2: return {detail::blockSortAvx2, detail::blockMergeSortAvx2};
    case Isa::Avx512: return {detail::blockSortAvx512, detail::blockMergeSortAvx512};
#endif
    default: return {detail::blockSortScalar, detail::blockMergeSortScalar};
  }
}

Isa defaultIsa() {
  if (const char* env = std::getenv("DEEPIMAGE_SORT_ISA")) {
    for (Isa isa : kAllIsas)
      if (std::strcmp(env, isaName(isa)) == 0 && isaSupported(isa)) return isa;
  }
  return bestIsa();
}

// The kernel pointers are read on every call; relaxed atomics make forceIsa from a test well
// defined without costing more than a plain load.
struct ActivePath {
  std::atomic<Isa> isa;
  std::atomic<detail::BlockSortFn> blockSort;
  std::atomic<detail::BlockMergeSortFn> blockMergeSort;
};

ActivePath makeActivePath() {
  const Isa isa = defaultIsa();
  const Kernels k = kernelsFor(isa);
  return {isa, k.blockSort, k.blockMergeSort};
}

ActivePath& activePath() {
  static ActivePath path = makeActivePath();
  return path;
}

}  // namespace

const char* isaName(Isa isa) {
  switch (isa) {
    case Isa::Avx2: return "avx2";
    case Isa::Avx512: return "avx512";
    default: return "scalar";
  }
}

bool isaSupported(Isa isa) {
  switch (isa) {
#if DEEPIMAGE_SORT_X86
    case Isa::Avx2: return __builtin_cpu_supports("avx2");
    case Isa::Avx512:
      // VL for the 256-bit min/max and masked loads of the 4-key network.
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
#endif
    case Isa::Scalar: return true;
    default: return false;
  }
}

Isa bestIsa() {
  if (isaSupported(Isa::Avx512)) return Isa::Avx512;
  if (isaSupported(Isa::Avx2)) return Isa::Avx2;
  return Isa::Scalar;
}

Isa activeIsa() {
  return activePath().isa.load(std::memory_order_relaxed);
}

bool forceIsa(Isa isa) {
  if (!isaSupported(isa)) return false;
  ActivePath& path = activePath();
  const Kernels k = kernelsFor(isa);
  path.isa.store(isa, std::memory_order_relaxed);
  path.blockSort.store(k.blockSort, std::memory_order_relaxed);
  path.blockMergeSort.store(k.blockMergeSort, std::memory_order_relaxed);
  return true;
}

void resetIsa() {
  forceIsa(defaultIsa());
}

namespace detail {

BlockSortFn activeBlockSort() {
  return activePath().blockSort.load(std::memory_order_relaxed);
}

BlockMergeSortFn activeBlockMergeSort() {
  return activePath().blockMergeSort.load(std::memory_order_relaxed);
}

}  // namespace detail

// An unsupported request degrades to the scalar path rather than faulting.
void blockSort(uint64_t* keys, int n, Isa isa) {
  kernelsFor(isaSupported(isa) ? isa : Isa::Scalar).blockSort(keys, n);
}

void blockMergeSort(uint64_t* keys, int n, uint64_t* scratch, Isa isa) {
  kernelsFor(isaSupported(isa) ? isa : Isa::Scalar).blockMergeSort(keys, n, scratch);
}

}  // namespace deepimage::sort
