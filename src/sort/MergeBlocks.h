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
// The search is a branch-free pairwise tournament over a compile-time number of heads kMaxK (the
// thesis unrolls its loop over MAX_K): the same winner as a left-to-right scan, but the compares
// form a tree of depth log2(kMaxK) instead of a chain. mergeBlocks picks kMaxK as the next power of
// two >= k, so at most half the heads are sentinels (as with BMA's intervals in the thesis). Two
// blocks get a variant that keeps everything in registers (see mergeTwo).
//
// Measured on Zen 4 with lists the branch predictor cannot memorise (bench/SortKernelsBench.cpp):
// a plain ?: tournament compiles to unpredictable branches and was 2-3x slower at k >= 4; an
// equality-mask argmin and a loser tree were no faster up to k = 32.
//
// Beyond kMaxLinearMergeBlocks blocks, where the thesis notes "a heap may be beneficial for larger
// k", a binary heap of block cursors takes over; its storage is a stack array up to
// kMaxStackHeapBlocks blocks and a heap-allocated vector only beyond that (lists of more than
// 32768 keys). Every n is merged exactly.
//
// On a CPU this single merge costs more than the block sort once k > 2 (several ns per key, growing
// with k); blockMergeSort (BlockSort.h), which merges the blocks pairwise in SIMD registers, is the
// faster way to a fully sorted list there.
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

// Branch-free select: the tournament's outcomes are data-dependent coin flips, and GCC turns a
// plain ?: on them into unpredictable branches, which cost more than the whole search.
template <class T>
[[gnu::always_inline]] inline T selectIf(bool c, T ifTrue, T ifFalse) {
  const T mask = T(0) - T(c);
  return (ifTrue & mask) | (ifFalse & ~mask);
}

template <bool kAscending>
struct MergeWinner {
  MergeHead<kAscending> key;
  int block;
  int cursor;
};

// Winner (smallest front to back, largest back to front) of head[kLo, kLo + kCount); ties go to
// the lower block, as in a linear scan.
template <bool kAscending, int kLo, int kCount>
[[gnu::always_inline]] inline MergeWinner<kAscending> pickWinner(const MergeHead<kAscending>* head,
                                                                 const int* cursor) {
  if constexpr (kCount == 1) {
    return {head[kLo], kLo, cursor[kLo]};
  } else {
    const auto a = pickWinner<kAscending, kLo, kCount / 2>(head, cursor);
    const auto b = pickWinner<kAscending, kLo + kCount / 2, kCount - kCount / 2>(head, cursor);
    const bool takeB = kAscending ? b.key < a.key : b.key > a.key;
    return {selectIf(takeB, b.key, a.key), selectIf(takeB, b.block, a.block),
            selectIf(takeB, b.cursor, a.cursor)};
  }
}

// The new head of a block whose cursor just stepped to c: keys[c] if c is still inside that block,
// else kExhausted. The load is clamped to a valid address so it can issue before the test is
// known.
template <bool kAscending>
[[gnu::always_inline]] inline MergeHead<kAscending> nextHead(const uint64_t* keys, int n, int c) {
  using Head = MergeHead<kAscending>;
  if constexpr (kAscending) {
    const Head key = Head(keys[c < n ? c : n - 1]);
    return selectIf(c % kBlock != 0 && c < n, key, kExhausted<kAscending>);
  } else {
    const Head key = Head(keys[c > 0 ? c : 0]);
    return selectIf((c + 1) % kBlock != 0 && c >= 0, key, kExhausted<kAscending>);
  }
}

// First head index of block b in merge order: its first key front to back, its last back to
// front.
template <bool kAscending>
[[gnu::always_inline]] inline int firstIndex(int b, int n) {
  const int end = (b + 1) * kBlock < n ? (b + 1) * kBlock : n;
  return kAscending ? b * kBlock : end - 1;
}

// Two blocks (33 to 64 keys, BMA's next interval after a single block). Listing 5.6's update
// loop runs over every register with `if (j == b)` so that each is addressed by a constant; here
// that keeps both heads, a one-key lookahead per block and the cursors in general registers, and
// the lookahead takes the memory load off the critical path from one winner to the next.
template <bool kAscending, class Visit>
inline void mergeTwo(const uint64_t* keys, int n, Visit& visit) {
  using Head = MergeHead<kAscending>;
  constexpr int kStep = kAscending ? 1 : -1;
  Head head[2];
  Head ahead[2];  // the key after the head in merge order, or kExhausted
  int cursor[2];  // index of ahead[]
  for (int b = 0; b < 2; ++b) {
    const int first = firstIndex<kAscending>(b, n);
    head[b] = Head(keys[first]);
    cursor[b] = first + kStep;
    ahead[b] = nextHead<kAscending>(keys, n, cursor[b]);
  }
  for (int i = 0; i < n; ++i) {
    const bool takeB = kAscending ? head[1] < head[0] : head[1] > head[0];
    if (!visitKey(visit, uint64_t(selectIf(takeB, head[1], head[0])))) return;
    const int c = selectIf(takeB, cursor[1], cursor[0]) + kStep;
    const Head fresh = nextHead<kAscending>(keys, n, c);
    for (int j = 0; j < 2; ++j) {
      const bool won = takeB == (j == 1);
      head[j] = selectIf(won, ahead[j], head[j]);
      ahead[j] = selectIf(won, fresh, ahead[j]);
      cursor[j] = selectIf(won, c, cursor[j]);
    }
  }
}

// The linear search of listing 5.6 over kMaxK >= k heads (unused ones hold kExhausted), as a
// branch-free tournament. Past two blocks the register file cannot hold every head, lookahead and
// cursor, so only the winner's slot is rewritten.
template <int kMaxK, bool kAscending, class Visit>
inline void mergeLinear(const uint64_t* keys, int n, Visit& visit) {
  if constexpr (kMaxK == 2) {
    if (n > kBlock) return mergeTwo<kAscending>(keys, n, visit);
  }
  using Head = MergeHead<kAscending>;
  constexpr int kStep = kAscending ? 1 : -1;
  const int k = (n + kBlock - 1) / kBlock;
  Head head[kMaxK];
  int cursor[kMaxK];  // index of head[]
  for (int b = 0; b < kMaxK; ++b) {
    cursor[b] = b < k ? firstIndex<kAscending>(b, n) : 0;
    head[b] = b < k ? Head(keys[cursor[b]]) : kExhausted<kAscending>;
  }
  for (int i = 0; i < n; ++i) {
    const auto winner = pickWinner<kAscending, 0, kMaxK>(head, cursor);
    if (!visitKey(visit, uint64_t(winner.key))) return;
    const int c = winner.cursor + kStep;
    cursor[winner.block] = c;
    head[winner.block] = nextHead<kAscending>(keys, n, c);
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
  for (int b = 0; b < size; ++b) heap[b] = firstIndex<kAscending>(b, n);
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
