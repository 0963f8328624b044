#pragma once
// The k-way merge of register-sorted blocks, the second half of the thesis's RBS (section 5.3,
// listing 5.6, figure 5.2). After blockSort, keys[0, n) is k = ceil(n / kBlock) sorted blocks;
// a single k-way merge visits every key in order without writing a merged copy (OIT only needs
// the order once, for blending), by repeated linear search over the k block heads held in a
// fixed-size local array.
//
// Exhausted blocks hold a sentinel that never wins (UINT64_MAX front to back, INT64_MIN back to
// front, compared signed), so the search needs no per-block bounds test; a block's end is implied
// by its cursor reaching a block boundary (the thesis's "number of remaining elements can be
// calculated implicitly").
//
// The search is done as a pairwise tournament over a compile-time number of heads kMaxK (the
// thesis unrolls its loop over MAX_K): the same winner as a left-to-right scan, but the compares
// form a tree of depth log2(kMaxK) rather than a chain of kMaxK, so they overlap. mergeBlocks picks
// kMaxK as the next power of two >= k, so at most half the heads are sentinels (as with BMA's
// intervals in the thesis).
//
// Beyond kMaxLinearMergeBlocks blocks, where the thesis notes "a heap may be beneficial for larger
// k", a binary heap of block cursors takes over; its storage is a stack array up to
// kMaxStackHeapBlocks blocks and a heap-allocated vector only beyond that (lists of more than
// 32768 keys). Every n is merged exactly.
//
// Precondition: keys < 2^63 (every Fragment::key()). `visit(uint64_t key)` may return void, or
// bool where false stops the merge early (e.g. front-to-back compositing once opaque).
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include "sort/BlockSort.h"

namespace deepimage::sort {

// The largest k merged by linear search, the thesis's MAX_K; 32 blocks of 32 keys = 1024 keys.
inline constexpr int kMaxLinearMergeBlocks = 32;
inline constexpr int kMaxLinearMergeKeys = kMaxLinearMergeBlocks * kBlock;
// The largest k whose merge heap lives on the stack (4 KiB); 32768 keys.
inline constexpr int kMaxStackHeapBlocks = 1024;

namespace detail {

template <class Visit>
[[gnu::always_inline]] inline bool visitKey(Visit& visit, uint64_t key) {
  if constexpr (std::is_same_v<std::invoke_result_t<Visit&, uint64_t>, bool>) {
    return visit(key);
  } else {
    visit(key);
    return true;
  }
}

// Front to back the heads are compared unsigned with a UINT64_MAX sentinel; back to front signed
// with an INT64_MIN sentinel, which is below every key < 2^63, key 0 included.
template <bool kAscending>
using MergeHead = std::conditional_t<kAscending, uint64_t, int64_t>;

template <bool kAscending>
inline constexpr MergeHead<kAscending> kExhausted = kAscending ? MergeHead<kAscending>(UINT64_MAX)
                                                               : MergeHead<kAscending>(INT64_MIN);

template <bool kAscending>
struct MergeWinner {
  MergeHead<kAscending> key;
  int block;
};

// Winner (smallest front to back, largest back to front) of head[kLo, kLo + kCount); ties go to
// the lower block, as in a linear scan.
template <bool kAscending, int kLo, int kCount>
[[gnu::always_inline]] inline MergeWinner<kAscending> pickWinner(
    const MergeHead<kAscending>* head) {
  if constexpr (kCount == 1) {
    return {head[kLo], kLo};
  } else {
    const auto a = pickWinner<kAscending, kLo, kCount / 2>(head);
    const auto b = pickWinner<kAscending, kLo + kCount / 2, kCount - kCount / 2>(head);
    const bool takeB = kAscending ? b.key < a.key : b.key > a.key;
    return takeB ? b : a;
  }
}

template <int kMaxK, bool kAscending, class Visit>
inline void mergeLinear(const uint64_t* keys, int n, Visit& visit) {
  using Head = MergeHead<kAscending>;
  const int k = (n + kBlock - 1) / kBlock;
  Head head[kMaxK];
  // Front to back: the index of each block's head. Back to front: that index + 1, so the block
  // is exhausted when the cursor reaches a multiple of kBlock (its start), as front to back.
  int cursor[kMaxK];
  for (int b = 0; b < kMaxK; ++b) {
    if (b < k) {
      const int end = (b + 1) * kBlock < n ? (b + 1) * kBlock : n;
      cursor[b] = kAscending ? b * kBlock : end;
      head[b] = Head(keys[kAscending ? cursor[b] : cursor[b] - 1]);
    } else {
      cursor[b] = 0;
      head[b] = kExhausted<kAscending>;
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto winner = pickWinner<kAscending, 0, kMaxK>(head);
    if (!visitKey(visit, uint64_t(winner.key))) return;
    const int b = winner.block;
    if constexpr (kAscending) {
      const int c = ++cursor[b];
      head[b] = c % kBlock != 0 && c < n ? keys[c] : kExhausted<kAscending>;
    } else {
      const int c = --cursor[b];
      head[b] = c % kBlock != 0 ? Head(keys[c - 1]) : kExhausted<kAscending>;
    }
  }
}

// Heap merge for large k. heap[] holds block cursors (the index of each block's head), ordered
// by the key there: a min-heap front to back, a max-heap back to front.
template <bool kAscending, class Visit>
[[gnu::noinline]] void mergeHeap(const uint64_t* keys, int n, Visit& visit, int* heap) {
  const auto before = [keys](int a, int b) {
    return kAscending ? keys[a] < keys[b] : keys[a] > keys[b];
  };
  int size = (n + kBlock - 1) / kBlock;
  for (int b = 0; b < size; ++b) {
    const int end = (b + 1) * kBlock < n ? (b + 1) * kBlock : n;
    heap[b] = kAscending ? b * kBlock : end - 1;
  }
  const auto siftDown = [&](int root) {
    const int c = heap[root];
    for (;;) {
      int child = 2 * root + 1;
      if (child >= size) break;
      if (child + 1 < size && before(heap[child + 1], heap[child])) ++child;
      if (!before(heap[child], c)) break;
      heap[root] = heap[child];
      root = child;
    }
    heap[root] = c;
  };
  for (int i = size / 2 - 1; i >= 0; --i) siftDown(i);
  while (size > 0) {
    const int c = heap[0];
    if (!visitKey(visit, keys[c])) return;
    const bool more = kAscending ? (c + 1) % kBlock != 0 && c + 1 < n : c % kBlock != 0;
    if (more)
      heap[0] = kAscending ? c + 1 : c - 1;
    else
      heap[0] = heap[--size];
    siftDown(0);
  }
}

template <bool kAscending, class Visit>
inline void mergeBlocksImpl(const uint64_t* keys, int n, Visit& visit) {
  if (n <= kBlock) {
    // One block: already sorted, no merge.
    for (int i = 0; i < n; ++i)
      if (!visitKey(visit, keys[kAscending ? i : n - 1 - i])) return;
    return;
  }
  const int k = (n + kBlock - 1) / kBlock;
  if (k <= 2) return mergeLinear<2, kAscending>(keys, n, visit);
  if (k <= 4) return mergeLinear<4, kAscending>(keys, n, visit);
  if (k <= 8) return mergeLinear<8, kAscending>(keys, n, visit);
  if (k <= 16) return mergeLinear<16, kAscending>(keys, n, visit);
  if (k <= kMaxLinearMergeBlocks)
    return mergeLinear<kMaxLinearMergeBlocks, kAscending>(keys, n, visit);
  if (k <= kMaxStackHeapBlocks) {
    int heap[kMaxStackHeapBlocks];
    return mergeHeap<kAscending>(keys, n, visit, heap);
  }
  std::vector<int> heap(static_cast<size_t>(k));
  mergeHeap<kAscending>(keys, n, visit, heap.data());
}

}  // namespace detail

// Visits the keys of the blockSort-ed keys[0, n) in ascending order (front to back), any n >= 0.
template <class Visit>
inline void mergeBlocks(const uint64_t* keys, int n, Visit&& visit) {
  detail::mergeBlocksImpl<true>(keys, n, visit);
}

// Visits them in descending order (back to front, for `over` compositing).
template <class Visit>
inline void mergeBlocksBackToFront(const uint64_t* keys, int n, Visit&& visit) {
  detail::mergeBlocksImpl<false>(keys, n, visit);
}

// The linear-search merge with a caller-chosen head count, for BMA to instantiate per interval:
// requires ceil(n / kBlock) <= kMaxK (kMaxK <= 64 keeps the unrolled search sensible).
template <int kMaxK, class Visit>
inline void mergeBlocksLinear(const uint64_t* keys, int n, Visit&& visit) {
  static_assert(kMaxK >= 1 && kMaxK <= 64);
  detail::mergeLinear<kMaxK, true>(keys, n, visit);
}

template <int kMaxK, class Visit>
inline void mergeBlocksLinearBackToFront(const uint64_t* keys, int n, Visit&& visit) {
  static_assert(kMaxK >= 1 && kMaxK <= 64);
  detail::mergeLinear<kMaxK, false>(keys, n, visit);
}

// Register-based block sort (RBS) as a plain sort: blockSort, then the merge written to scratch
// (n keys) and copied back, so keys[0, n) ends fully sorted. Mainly for tests; the resolve
// consumes mergeBlocks directly.
inline void rbsSort(uint64_t* keys, int n, uint64_t* scratch) {
  blockSort(keys, n);
  if (n <= kBlock) return;
  uint64_t* out = scratch;
  mergeBlocks(keys, n, [&out](uint64_t key) { *out++ = key; });
  std::memcpy(keys, scratch, sizeof(uint64_t) * size_t(n));
}

// The same with a given block sort path.
inline void rbsSort(uint64_t* keys, int n, uint64_t* scratch, Isa isa) {
  blockSort(keys, n, isa);
  if (n <= kBlock) return;
  uint64_t* out = scratch;
  mergeBlocks(keys, n, [&out](uint64_t key) { *out++ = key; });
  std::memcpy(keys, scratch, sizeof(uint64_t) * size_t(n));
}

}  // namespace deepimage::sort
