// Register block sort, AVX2 path (thesis section 5.3, figure 5.2): a block of 32 keys in 8 ymm
// registers (4 x u64 each), sorted by the same all-ascending bitonic network as the AVX-512 path
// (see BlockSortAvx512.cpp for its shape). AVX2 has no 64-bit min/max, so a stage is a signed
// compare (keys < 2^63, so signed order is key order) and a blend; the lanes of a mask take the
// max by inverting the compare there.
//
// Partial blocks are padded with INT64_MAX only up to the next size class: 4, 8, 16 or 32 keys.
//
// Compiled with -mavx2; everything here except the entry point has internal linkage (see
// BlockSortIsa.h for why).
#include <immintrin.h>

#include <cstdint>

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

// Sorts the 4 * kRegs keys in r[0, kRegs) as one ascending sequence.
template <int kRegs>
inline void sortRegs(V* r) {
  if constexpr (kRegs == 1) {
    r[0] = sortLanes(r[0]);
  } else {
    constexpr int kHalf = kRegs / 2;
    sortRegs<kHalf>(r);
    sortRegs<kHalf>(r + kHalf);
    // Reverse the upper run in place (register order and lanes), then compare it element-wise
    // with the lower: the minima form a bitonic sequence below the maxima.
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
}

template <int kRegs>
inline void sortFull(uint64_t* keys) {
  V r[kRegs];
  for (int j = 0; j < kRegs; ++j) r[j] = _mm256_loadu_si256(reinterpret_cast<const V*>(keys) + j);
  sortRegs<kRegs>(r);
  for (int j = 0; j < kRegs; ++j) _mm256_storeu_si256(reinterpret_cast<V*>(keys) + j, r[j]);
}

// Sorts m keys, 4 * (kRegs / 2) < m <= 4 * kRegs (or 1 < m <= 4 for one register), padding the
// rest of the network. maskload/maskstore touch only the lanes < m, so nothing past the list is
// read or written.
template <int kRegs>
inline void sortPartial(uint64_t* keys, int m) {
  const V pad = _mm256_set1_epi64x(kPad);
  const V laneIndex = _mm256_set_epi64x(3, 2, 1, 0);
  long long* p = reinterpret_cast<long long*>(keys);
  V r[kRegs];
  V mask[kRegs];
  for (int j = 0; j < kRegs; ++j) {
    mask[j] = _mm256_cmpgt_epi64(_mm256_set1_epi64x(m - kLanes * j), laneIndex);
    r[j] = _mm256_blendv_epi8(pad, _mm256_maskload_epi64(p + kLanes * j, mask[j]), mask[j]);
  }
  sortRegs<kRegs>(r);
  for (int j = 0; j < kRegs; ++j) _mm256_maskstore_epi64(p + kLanes * j, mask[j], r[j]);
}

}  // namespace

void blockSortAvx2(uint64_t* keys, int n) {
  int s = 0;
  for (; s + 32 <= n; s += 32) sortFull<8>(keys + s);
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

}  // namespace deepimage::sort::detail
