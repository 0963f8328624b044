// Register block sort, AVX2 path (thesis section 5.3, figure 5.2): a block of 32 keys in 8 ymm
// registers (4 x u64 each), sorted by the same all-ascending bitonic network as the AVX-512 path
// (see BlockSortAvx512.cpp for its shape). AVX2 has no 64-bit min/max, so a stage is a signed
// compare (keys < 2^63, so signed order is key order) and a blend; the lanes of a mask take the
// max by inverting the compare there.
//
// Partial blocks are padded with INT64_MAX only up to the next size class: 4, 8, 16 or 32 keys,
// and stored back with plain stores (see storeTail). blockMergeSortAvx2 merges the sorted blocks
// pairwise as the AVX-512 path does, 8 keys (two registers) per step.
//
// Compiled with -mavx2; everything here except the entry points has internal linkage (see
// BlockSortIsa.h for why).
#include <immintrin.h>

#include <cstdint>
#include <cstring>

#include "sort/BlockSortIsa.h"

namespace deepimage::sort::detail {

namespace {

using V = __m256i;

constexpr int kLanes = 4;
constexpr int64_t kPad = INT64_MAX;  // above every key (keys < 2^63), so padding sorts last

// All-ones in the lanes that take the max when the partner is i ^ 1, and i ^ 2 / i ^ 3.
inline V max1() {
  return _mm256_set_epi64x(-1, 0, -1, 0);
}
inline V max2() {
  return _mm256_set_epi64x(-1, -1, 0, 0);
}

// One network stage: min lanes take the partner where it is smaller, max lanes where it is not.
inline V stage(V v, V partner, V maxLanes) {
  const V partnerSmaller = _mm256_cmpgt_epi64(v, partner);
  return _mm256_blendv_epi8(v, partner, _mm256_xor_si256(partnerSmaller, maxLanes));
}

inline void minMax(V& a, V& b) {
  const V bSmaller = _mm256_cmpgt_epi64(a, b);
  const V lo = _mm256_blendv_epi8(a, b, bSmaller);
  b = _mm256_blendv_epi8(b, a, bSmaller);
  a = lo;
}

inline V xor1(V v) {
  return _mm256_shuffle_epi32(v, 0x4E);
}
inline V xor2(V v) {
  return _mm256_permute4x64_epi64(v, 0x4E);
}
inline V reverse(V v) {
  return _mm256_permute4x64_epi64(v, 0x1B);
}

// Sorts the 4 lanes of v: merges of width 2 and 4.
inline V sortLanes(V v) {
  v = stage(v, xor1(v), max1());
  v = stage(v, reverse(v), max2());
  return stage(v, xor1(v), max1());
}

// Sorts a bitonic v.
inline V mergeLanes(V v) {
  v = stage(v, xor2(v), max2());
  return stage(v, xor1(v), max1());
}

template <int kRegs>
inline void mergeBitonic(V* r) {
  if constexpr (kRegs == 1) {
    r[0] = mergeLanes(r[0]);
  } else {
    constexpr int kHalf = kRegs / 2;
    for (int i = 0; i < kHalf; ++i) minMax(r[i], r[i + kHalf]);
    mergeBitonic<kHalf>(r);
    mergeBitonic<kHalf>(r + kHalf);
  }
}

// Merges the sorted runs r[0, kRegs / 2) and r[kRegs / 2, kRegs) into one: reverse the upper run
// in place (register order and lanes) and compare it element-wise with the lower; the minima form
// a bitonic sequence below the maxima.
template <int kRegs>
inline void mergeSorted(V* r) {
  constexpr int kHalf = kRegs / 2;
  for (int i = 0; i < kHalf / 2; ++i) {
    const V t = r[kHalf + i];
    r[kHalf + i] = r[kRegs - 1 - i];
    r[kRegs - 1 - i] = t;
  }
  for (int i = 0; i < kHalf; ++i) {
    r[kHalf + i] = reverse(r[kHalf + i]);
    minMax(r[i], r[kHalf + i]);
  }
  mergeBitonic<kHalf>(r);
  mergeBitonic<kHalf>(r + kHalf);
}

// Sorts the 4 * kRegs keys in r[0, kRegs) as one ascending sequence.
template <int kRegs>
inline void sortRegs(V* r) {
  if constexpr (kRegs == 1) {
    r[0] = sortLanes(r[0]);
  } else {
    sortRegs<kRegs / 2>(r);
    sortRegs<kRegs / 2>(r + kRegs / 2);
    mergeSorted<kRegs>(r);
  }
}

template <int kRegs>
inline void sortFull(uint64_t* keys) {
  V r[kRegs];
  for (int j = 0; j < kRegs; ++j) r[j] = _mm256_loadu_si256(reinterpret_cast<const V*>(keys) + j);
  sortRegs<kRegs>(r);
  for (int j = 0; j < kRegs; ++j) _mm256_storeu_si256(reinterpret_cast<V*>(keys) + j, r[j]);
}

// Writes the first `count` (1 to 3) lanes of v to dst with plain stores confined to
// dst[0, count). Not maskstore: a later load overlapping a masked store's 32 bytes (the next list,
// if lists are packed or a scratch buffer is reused) cannot be forwarded from it and stalls.
inline void storeTail(uint64_t* dst, V v, int count) {
  __m128i* out = reinterpret_cast<__m128i*>(dst);
  if (count == 1) {
    _mm_storel_epi64(out, _mm256_castsi256_si128(v));
  } else {
    _mm_storeu_si128(out, _mm256_castsi256_si128(v));
    // Lanes 1 and 2 for the third key (overlapping the first store).
    if (count == 3)
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 1),
                       _mm256_castsi256_si128(_mm256_permute4x64_epi64(v, 0x39)));
  }
}

// Loads keys[0, m) into r[0, kRegs) (m may be <= 0 or beyond the registers), padding the rest.
// maskload reads only the lanes < m, so nothing past the list is touched.
template <int kRegs>
inline void loadPadded(V* r, const uint64_t* keys, int m) {
  const V pad = _mm256_set1_epi64x(kPad);
  const V laneIndex = _mm256_set_epi64x(3, 2, 1, 0);
  const long long* in = reinterpret_cast<const long long*>(keys);
  for (int j = 0; j < kRegs; ++j) {
    const V mask = _mm256_cmpgt_epi64(_mm256_set1_epi64x(m - kLanes * j), laneIndex);
    r[j] = _mm256_blendv_epi8(pad, _mm256_maskload_epi64(in + kLanes * j, mask), mask);
  }
}

// Stores the first m (1 to 4 * kRegs) keys of r[0, kRegs): whole registers, then the partial one.
template <int kRegs>
inline void storeFirst(uint64_t* keys, const V* r, int m) {
  for (int j = 0; j < kRegs; ++j) {
    const int count = m - kLanes * j;
    if (count >= kLanes) {
      _mm256_storeu_si256(reinterpret_cast<V*>(keys) + j, r[j]);
    } else {
      if (count > 0) storeTail(keys + kLanes * j, r[j], count);
      return;
    }
  }
}

// Sorts m keys, 4 * (kRegs / 2) < m <= 4 * kRegs (or 1 < m <= 4 for one register), padding the
// rest of the network.
template <int kRegs>
inline void sortPartial(uint64_t* keys, int m) {
  V r[kRegs];
  loadPadded<kRegs>(r, keys, m);
  sortRegs<kRegs>(r);
  storeFirst<kRegs>(keys, r, m);
}

// Keys per merge step: two registers, so each step's run choice covers 8 keys.
constexpr int kChunk = 2 * kLanes;

// Merges sorted a[0, na) and b[0, nb) (both non-empty) into out, as the AVX-512 path does (see
// BlockSortAvx512.cpp): a 16-key bitonic merge per step, whose lower half is final and whose upper
// half meets the next chunk of whichever run has the smaller next key, chosen with selects.
void mergeRunsVector(const uint64_t* a, int na, const uint64_t* b, int nb, uint64_t* out) {
  const int total = na + nb;
  // r[0, 2): the chunk being output next; r[2, 4): the larger keys carried to the next step.
  V r[4];
  loadPadded<2>(r, a, na);
  loadPadded<2>(r + 2, b, nb);
  int ia = kChunk;
  int ib = kChunk;
  for (int written = 0;; written += kChunk) {
    mergeSorted<4>(r);
    const int left = total - written;
    if (left <= kChunk) {
      storeFirst<2>(out + written, r, left);
      return;
    }
    storeFirst<2>(out + written, r, kChunk);
    // An exhausted run's next key reads as above every key, so the other run is chosen; once
    // both are exhausted the remaining keys are all in r[2, 4).
    const uint64_t nextA = ia < na ? a[ia] : UINT64_MAX;
    const uint64_t nextB = ib < nb ? b[ib] : UINT64_MAX;
    if (nextA == UINT64_MAX && nextB == UINT64_MAX) {
      storeFirst<2>(out + written + kChunk, r + 2, left - kChunk);
      return;
    }
    const bool takeA = nextA <= nextB;
    const uint64_t* run = takeA ? a : b;
    const int i = takeA ? ia : ib;
    loadPadded<2>(r, run + i, (takeA ? na : nb) - i);
    ia += takeA ? kChunk : 0;
    ib += takeA ? 0 : kChunk;
  }
}

}  // namespace

void blockSortAvx2(uint64_t* keys, int n) {
  int s = 0;
  for (; s + kBlockKeys <= n; s += kBlockKeys) sortFull<8>(keys + s);
  const int m = n - s;
  if (m > 16)
    sortPartial<8>(keys + s, m);
  else if (m > 8)
    sortPartial<4>(keys + s, m);
  else if (m > 4)
    sortPartial<2>(keys + s, m);
  else if (m > 1)
    sortPartial<1>(keys + s, m);
}

void blockMergeSortAvx2(uint64_t* keys, int n, uint64_t* scratch) {
  blockSortAvx2(keys, n);
  uint64_t* src = keys;
  uint64_t* dst = scratch;
  for (int width = kBlockKeys; width < n; width *= 2) {
    for (int lo = 0; lo < n; lo += 2 * width) {
      const int mid = lo + width < n ? lo + width : n;
      const int hi = lo + 2 * width < n ? lo + 2 * width : n;
      if (mid == hi)
        std::memcpy(dst + lo, src + lo, sizeof(uint64_t) * size_t(hi - lo));
      else
        mergeRunsVector(src + lo, mid - lo, src + mid, hi - mid, dst + lo);
    }
    uint64_t* t = src;
    src = dst;
    dst = t;
  }
  if (src != keys) std::memcpy(keys, src, sizeof(uint64_t) * size_t(n));
}

}  // namespace deepimage::sort::detail
