// Register block sort (thesis section 5.3): run-time ISA dispatch and the scalar path, which is
// the thesis's own RS (listing 5.5) per block.
#include "sort/BlockSort.h"

#include <atomic>
#include <cstdlib>
#include <cstring>

#include "sort/BlockSortIsa.h"

namespace deepimage::sort {

namespace detail {

void blockSortScalar(uint64_t* keys, int n) {
  for (int s = 0; s < n; s += kBlock)
    registerSort<kBlock>(keys + s, n - s < kBlock ? n - s : kBlock);
}

}  // namespace detail

namespace {

constexpr Isa kAllIsas[] = {Isa::Scalar, Isa::Avx2, Isa::Avx512};

detail::BlockSortFn kernelFor(Isa isa) {
  switch (isa) {
#if DEEPIMAGE_SORT_X86
    case Isa::Avx2: return detail::blockSortAvx2;
    case Isa::Avx512: return detail::blockSortAvx512;
#endif
    default: return detail::blockSortScalar;
  }
}

Isa defaultIsa() {
  if (const char* env = std::getenv("DEEPIMAGE_SORT_ISA")) {
    for (Isa isa : kAllIsas)
      if (std::strcmp(env, isaName(isa)) == 0 && isaSupported(isa)) return isa;
  }
  return bestIsa();
}

// The kernel pointer is read on every blockSort call; relaxed atomics make forceIsa from a test
// well defined without costing more than a plain load.
struct ActivePath {
  std::atomic<Isa> isa;
  std::atomic<detail::BlockSortFn> fn;
};

ActivePath makeActivePath() {
  const Isa isa = defaultIsa();
  return {isa, kernelFor(isa)};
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
  path.isa.store(isa, std::memory_order_relaxed);
  path.fn.store(kernelFor(isa), std::memory_order_relaxed);
  return true;
}

void resetIsa() {
  forceIsa(defaultIsa());
}

namespace detail {

BlockSortFn activeBlockSort() {
  return activePath().fn.load(std::memory_order_relaxed);
}

}  // namespace detail

void blockSort(uint64_t* keys, int n, Isa isa) {
  // An unsupported request degrades to the scalar path rather than faulting.
  kernelFor(isaSupported(isa) ? isa : Isa::Scalar)(keys, n);
}

}  // namespace deepimage::sort
