#pragma once
// The per-pixel work of every technique: sort a pixel's keys with the technique's kernel and
// composite them. Templates on the sort and on the interval maximum (kMax, 0 = unknown, as in
// BASE) let BMA run a kernel specialised for each interval, the CPU counterpart of the
// thesis's per-interval shader programs (section 4.3).
#include <algorithm>
#include <glm/glm.hpp>

#include "deepimage/Composite.h"
#include "deepimage/Technique.h"
#include "sort/SortKernels.h"

namespace deepimage::resolve {

struct CompositeSpec {
  glm::vec4 background;
  CompositeOperator op;
  float earlyExit;  // under only; 0 = off
};

// Composites keys sorted ascending (front to back).
inline glm::vec4 compositeSorted(const uint64_t* keys, uint32_t n, const CompositeSpec& cs) {
  if (cs.op == CompositeOperator::Over) {
    glm::vec4 c = cs.background;
    for (uint32_t i = n; i-- > 0;) c = overStep(c, uint32_t(keys[i]));
    return c;
  }
  UnderAccumulator acc;
  for (uint32_t i = 0; i < n; ++i) {
    acc.add(uint32_t(keys[i]));
    if (acc.visibility < cs.earlyExit) break;
  }
  return acc.finish(cs.background);
}

// RBS: keys hold sorted blocks of 32; merge them and composite as the keys pop (listing 5.6).
template <uint32_t kMax>
inline glm::vec4 mergeAndComposite(const uint64_t* keys, uint32_t n, const CompositeSpec& cs) {
  constexpr int kHeads = int(kMax / sort::kBlock);
  if (cs.op == CompositeOperator::Over) {
    glm::vec4 c = cs.background;
    auto visit = [&c](uint64_t k) { c = overStep(c, uint32_t(k)); };
    if constexpr (kHeads >= 2 && kHeads <= 64)
      sort::mergeBlocksLinearBackToFront<kHeads>(keys, int(n), visit);
    else
      sort::mergeBlocksBackToFront(keys, int(n), visit);
    return c;
  }
  UnderAccumulator acc;
  auto visit = [&acc, &cs](uint64_t k) {
    acc.add(uint32_t(k));
    return !(acc.visibility < cs.earlyExit);
  };
  if constexpr (kHeads >= 2 && kHeads <= 64)
    sort::mergeBlocksLinear<kHeads>(keys, int(n), visit);
  else
    sort::mergeBlocks(keys, int(n), visit);
  return acc.finish(cs.background);
}

// Sorts keys[0, n) (n <= kMax when kMax > 0) for compositing, and returns true; or, where the
// kernel blends as it merges (RBS's two blocks), composites into merged and returns false.
// scratch holds n keys.
template <SortKind kSort, uint32_t kMax>
inline bool sortForComposite(uint64_t* keys, uint32_t n, uint64_t* scratch, const CompositeSpec& cs,
                             glm::vec4& merged) {
  const int count = int(n);
  if constexpr (kSort == SortKind::Insertion) {
    sort::insertionSort(keys, count);
  } else if constexpr (kSort == SortKind::InsertionMerge) {
    // Insertion for shallow lists, merge above 32 (thesis: intervals 33-64 and up).
    if (kMax != 0 && kMax <= 32)
      sort::insertionSort(keys, count);
    else
      sort::insertionMergeSort(keys, count, scratch);
  } else if constexpr (kSort == SortKind::Std) {
    std::sort(keys, keys + n);
  } else if constexpr (kSort == SortKind::Vq) {
    sort::vqSort(keys, count);
  } else {
    // RBS: one block sorts in registers; deeper lists sort blocks, then merge as they blend.
    // Deep image lists often arrive in order already (the thesis's hairball and planes are
    // drawn sorted): one early-exit pass finds an ascending or descending list and skips the
    // network, an adaptive step a CPU sort can afford and a GPU's lockstep lanes cannot.
    if (n > 2) {
      uint32_t i = 1;
      while (i < n && keys[i - 1] <= keys[i]) ++i;
      if (i == n) return true;
      if (i == 1) {
        while (i < n && keys[i - 1] >= keys[i]) ++i;
        if (i == n) {
          std::reverse(keys, keys + n);
          return true;
        }
      }
    }
    // On a CPU the registers of RS are SIMD registers: a block of up to 32 keys sorts in a
    // bitonic network (sort::blockSort), which measured 5-10x faster than the scalar unrolled
    // insertion network of listing 5.5 (sort::registerSort spills past 16 keys on x86-64).
    if constexpr (kMax != 0 && kMax <= 32) {
      sort::blockSort(keys, count);
    } else {
      if (n <= sort::kBlock) {
        sort::blockSort(keys, count);
      } else if (n <= 2 * sort::kBlock) {
        // Two blocks: the single k-way merge of listing 5.6 blends as it pops.
        sort::blockSort(keys, count);
        merged = mergeAndComposite<kMax>(keys, n, cs);
        return false;
      } else {
        // More blocks: on a CPU the k-way merge's search costs several ns a key and grows with
        // k, so the blocks are merged pairwise in SIMD registers instead (the thesis's
        // "hierarchical merge passes", section 5.5), then blended in one pass.
        sort::blockMergeSort(keys, count, scratch);
      }
    }
  }
  return true;
}

// Sorts keys[0, n) (n <= kMax when kMax > 0) and composites. scratch holds n keys.
template <SortKind kSort, uint32_t kMax>
inline glm::vec4 sortAndComposite(uint64_t* keys, uint32_t n, uint64_t* scratch,
                                  const CompositeSpec& cs) {
  glm::vec4 merged;
  return sortForComposite<kSort, kMax>(keys, n, scratch, cs, merged) ? compositeSorted(keys, n, cs)
                                                                     : merged;
}

}  // namespace deepimage::resolve
