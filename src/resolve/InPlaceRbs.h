#pragma once
// RBS-G on layouts whose lists are not contiguous (linked lists, linked pages, the coalesced
// LFB's strided lists): the blocks are sorted where they lie in LFB memory and merged from
// there (thesis section 5.3, "global memory directly"). A walker steps through a pixel's list
// in storage order; each block of 32 is gathered into registers, sorted, and written back in
// merge order, then one k-way merge follows a cursor per block, as listing 5.6 keeps blockIdx.
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/Composite.h"
#include "lfb/CoalescedLfb.h"
#include "lfb/LinkedListLfb.h"
#include "lfb/LinkedPagesLfb.h"
#include "resolve/PixelKernels.h"
#include "sort/SortKernels.h"

namespace deepimage::resolve {

inline uint64_t& keyAt(Fragment* f) {
  return *reinterpret_cast<uint64_t*>(f);
}

struct LinkedListWalker {
  lfb::LinkedListLfb& lfb;
  size_t pixel;
  using Pos = uint32_t;
  Pos begin() const { return lfb.head(pixel); }
  Pos next(Pos p) const { return lfb.next(p); }
  uint64_t& at(Pos p) const { return keyAt(lfb.data() + p); }
};

struct LinkedPagesWalker {
  lfb::LinkedPagesLfb& lfb;
  size_t pixel;
  struct Pos {
    uint32_t page, slot, inPage;
  };
  Pos begin() const {
    const uint32_t n = lfb.count(pixel), s = lfb.pageSize();
    return {lfb.head(pixel), 0, n % s ? n % s : s};  // the head page is the part-full one
  }
  Pos next(Pos p) const {
    if (p.slot + 1 < p.inPage) return {p.page, p.slot + 1, p.inPage};
    return {lfb.nextPage(p.page), 0, lfb.pageSize()};
  }
  uint64_t& at(Pos p) const { return keyAt(lfb.page(p.page) + p.slot); }
};

struct CoalescedWalker {
  lfb::CoalescedLfb& lfb;
  size_t pixel;
  using Pos = uint64_t;
  Pos begin() const { return lfb.base(lfb.tiled(pixel)); }
  Pos next(Pos p) const { return p + lfb::kBlockPixels; }
  uint64_t& at(Pos p) const { return keyAt(lfb.data() + p); }
};

// Sorts the pixel's n fragments block by block in place and composites them through a k-way
// merge. Blocks are written back in the order the merge consumes them: descending for `over`
// (back to front), ascending for `under`.
template <class Walker>
glm::vec4 inPlaceRbs(const Walker& w, uint32_t n, const CompositeSpec& cs,
                     std::vector<typename Walker::Pos>& cursors, std::vector<uint32_t>& left,
                     std::vector<uint64_t>& heads) {
  using Pos = typename Walker::Pos;
  const bool backToFront = cs.op == CompositeOperator::Over;
  const uint32_t blocks = (n + sort::kBlock - 1) / sort::kBlock;
  cursors.resize(blocks);
  left.resize(blocks);
  Pos p = w.begin();
  for (uint32_t b = 0; b < blocks; ++b) {
    const uint32_t m = std::min<uint32_t>(sort::kBlock, n - b * sort::kBlock);
    alignas(64) uint64_t regs[sort::kBlock];
    cursors[b] = p;
    left[b] = m;
    Pos q = p;
    for (uint32_t i = 0; i < m; ++i, q = i < m ? w.next(q) : q) regs[i] = w.at(q);
    sort::blockSort(regs, int(m));
    q = p;
    for (uint32_t i = 0; i < m; ++i) {
      w.at(q) = backToFront ? regs[m - 1 - i] : regs[i];
      if (i + 1 < m) q = w.next(q);
    }
    if (b + 1 < blocks) p = w.next(q);
  }
  // Keys are positive, so 0 never wins a max and UINT64_MAX never wins a min.
  const uint64_t exhausted = backToFront ? 0 : UINT64_MAX;
  heads.resize(blocks);
  for (uint32_t b = 0; b < blocks; ++b) heads[b] = w.at(cursors[b]);
  glm::vec4 c = cs.background;
  UnderAccumulator acc;
  for (uint32_t i = 0; i < n; ++i) {
    uint32_t best = 0;
    for (uint32_t b = 1; b < blocks; ++b)
      if (backToFront ? heads[b] > heads[best] : heads[b] < heads[best]) best = b;
    const uint64_t key = heads[best];
    if (backToFront) {
      c = overStep(c, uint32_t(key));
    } else {
      acc.add(uint32_t(key));
      if (acc.visibility < cs.earlyExit) break;
    }
    if (--left[best]) {
      cursors[best] = w.next(cursors[best]);
      heads[best] = w.at(cursors[best]);
    } else {
      heads[best] = exhausted;
    }
  }
  return backToFront ? c : acc.finish(cs.background);
}

}  // namespace deepimage::resolve
