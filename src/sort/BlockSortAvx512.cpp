// Register block sort, AVX-512 path (thesis section 5.3, figure 5.2). The thesis sorts a block of
// 32 fragments in GPU registers with RS; here the 32 keys live in 4 zmm registers (8 x u64 each)
// and are sorted by a bitonic network built from unsigned min/max and in-register permutes, with
// no memory traffic between the load and the store.
//
// Network shape (all stages ascending, "reversal" form of bitonic sort): every stage compares
// lane i with a partner lane and the lanes of a fixed mask take the max, the others the min. To
// merge two sorted runs, the second is reversed and compared element-wise with the first; each of
// the resulting halves is bitonic and lies wholly below/above the other, so a half-cleaner
// cascade sorts it.
//
// Partial blocks use masked loads that fill absent lanes with INT64_MAX (sorts last, never
// stored) and only the next size class of network: 4 keys (one ymm, AVX-512VL), 8, 16 or 32;
// they are stored back with plain stores (see storeTail).
//
// blockMergeSortAvx512 then merges the sorted blocks pairwise, 8 keys per step through the same
// networks (see mergeRunsVector).
//
// Compiled with -mavx512f -mavx512vl; everything here except the entry points has internal
// linkage (see BlockSortIsa.h for why).
#include <immintrin.h>

#include <cstdint>
#include <cstring>

#include "sort/BlockSortIsa.h"

namespace deepimage::sort::detail {

namespace {

using V8 = __m512i;
using V4 = __m256i;

constexpr int kLanes = 8;
constexpr int64_t kPad = INT64_MAX;  // above every key (keys < 2^63), so padding sorts last

// Lanes that take the max in a stage whose partner is i ^ 1, i ^ 2 / i ^ 3, i ^ 4 / i ^ 7:
// those with that index bit set.
constexpr __mmask8 kMax1 = 0xAA;
constexpr __mmask8 kMax2 = 0xCC;
constexpr __mmask8 kMax4 = 0xF0;

// One network stage: each lane becomes min or max of itself and its partner.
inline V8 stage(V8 v, V8 partner, __mmask8 maxLanes) {
  const V8 lo = _mm512_min_epu64(v, partner);
  return _mm512_mask_max_epu64(lo, maxLanes, v, partner);
}

// Partner permutes, cheapest instruction for each: in-lane shuffles where the partner is within
// 128 or 256 bits, the cross-lane variable permute only for the full reversal.
inline V8 xor1(V8 v) {
  return _mm512_shuffle_epi32(v, _MM_PERM_BADC);
}
inline V8 xor2(V8 v) {
  return _mm512_permutex_epi64(v, 0x4E);
}
inline V8 xor3(V8 v) {
  return _mm512_permutex_epi64(v, 0x1B);
}
inline V8 xor4(V8 v) {
  return _mm512_shuffle_i64x2(v, v, 0x4E);
}
inline V8 reverse(V8 v) {
  return _mm512_permutexvar_epi64(_mm512_set_epi64(0, 1, 2, 3, 4, 5, 6, 7), v);
}

// Sorts the 8 lanes of v: merges of width 2, 4 and 8, each a reversal compare then half-cleaners.
inline V8 sortLanes(V8 v) {
  v = stage(v, xor1(v), kMax1);
  v = stage(v, xor3(v), kMax2);
  v = stage(v, xor1(v), kMax1);
  v = stage(v, reverse(v), kMax4);
  v = stage(v, xor2(v), kMax2);
  return stage(v, xor1(v), kMax1);
}

// Sorts a bitonic v (half-cleaners of width 8, 4, 2).
inline V8 mergeLanes(V8 v) {
  v = stage(v, xor4(v), kMax4);
  v = stage(v, xor2(v), kMax2);
  return stage(v, xor1(v), kMax1);
}

// Sorts the bitonic sequence r[0], ..., r[kRegs - 1]: a half-cleaner across registers, then each
// half recursively.
template <int kRegs>
inline void mergeBitonic(V8* r) {
  if constexpr (kRegs == 1) {
    r[0] = mergeLanes(r[0]);
  } else {
    constexpr int kHalf = kRegs / 2;
    for (int i = 0; i < kHalf; ++i) {
      const V8 lo = _mm512_min_epu64(r[i], r[i + kHalf]);
      r[i + kHalf] = _mm512_max_epu64(r[i], r[i + kHalf]);
      r[i] = lo;
    }
    mergeBitonic<kHalf>(r);
    mergeBitonic<kHalf>(r + kHalf);
  }
}

// Merges the sorted runs r[0, kRegs / 2) and r[kRegs / 2, kRegs) into one: compare the lower run
// with the upper run reversed, and the minima form a bitonic sequence entirely below the maxima,
// also bitonic.
template <int kRegs>
inline void mergeSorted(V8* r) {
  constexpr int kHalf = kRegs / 2;
  V8 lo[kHalf];
  V8 hi[kHalf];
  for (int i = 0; i < kHalf; ++i) {
    const V8 b = reverse(r[kRegs - 1 - i]);
    lo[i] = _mm512_min_epu64(r[i], b);
    hi[i] = _mm512_max_epu64(r[i], b);
  }
  for (int i = 0; i < kHalf; ++i) {
    r[i] = lo[i];
    r[kHalf + i] = hi[i];
  }
  mergeBitonic<kHalf>(r);
  mergeBitonic<kHalf>(r + kHalf);
}

// Sorts the 8 * kRegs keys in r[0, kRegs) as one ascending sequence.
template <int kRegs>
inline void sortRegs(V8* r) {
  if constexpr (kRegs == 1) {
    r[0] = sortLanes(r[0]);
  } else {
    sortRegs<kRegs / 2>(r);
    sortRegs<kRegs / 2>(r + kRegs / 2);
    mergeSorted<kRegs>(r);
  }
}

// Mask of the lanes < m of a register (m may be <= 0 or >= 8).
inline __mmask8 laneMask(int m) {
  return m >= kLanes ? __mmask8(0xFF) : m <= 0 ? __mmask8(0) : __mmask8((1u << m) - 1);
}

template <int kRegs>
inline void sortFull(uint64_t* keys) {
  V8 r[kRegs];
  for (int j = 0; j < kRegs; ++j) r[j] = _mm512_loadu_si512(keys + kLanes * j);
  sortRegs<kRegs>(r);
  for (int j = 0; j < kRegs; ++j) _mm512_storeu_si512(keys + kLanes * j, r[j]);
}

// Writes the first `count` (1 to 4) lanes of v to dst with plain stores confined to
// dst[0, count). A masked store would also touch only those lanes, but a later load overlapping
// its bytes (the next list, if lists are packed or a scratch buffer is reused) cannot be forwarded
// from it and stalls until it retires: measured 4x slower per list.
inline void storeTail(uint64_t* dst, V4 v, int count) {
  if (count == 4) {
    _mm256_storeu_si256(reinterpret_cast<V4*>(dst), v);
    return;
  }
  const __m128i low = _mm256_castsi256_si128(v);
  if (count == 1) {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst), low);
    return;
  }
  _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), low);
  if (count == 3)
    _mm_storel_epi64(reinterpret_cast<__m128i*>(dst + 2), _mm256_extracti128_si256(v, 1));
}

// The same for 1 to 8 lanes of a zmm: its halves in turn.
inline void storeTail(uint64_t* dst, V8 v, int count) {
  if (count == kLanes) {
    _mm512_storeu_si512(dst, v);
  } else if (count <= 4) {
    storeTail(dst, _mm512_castsi512_si256(v), count);
  } else {
    _mm256_storeu_si256(reinterpret_cast<V4*>(dst), _mm512_castsi512_si256(v));
    storeTail(dst + 4, _mm512_extracti64x4_epi64(v, 1), count - 4);
  }
}

// Stores the first m keys of r[0, kRegs): whole registers, then the partial one.
template <int kRegs>
inline void storePartial(uint64_t* keys, const V8* r, int m) {
  for (int j = 0; j < kRegs; ++j) {
    const int count = m - kLanes * j;
    if (count >= kLanes) {
      _mm512_storeu_si512(keys + kLanes * j, r[j]);
    } else {
      if (count > 0) storeTail(keys + kLanes * j, r[j], count);
      return;
    }
  }
}

// Sorts m keys, 8 * (kRegs / 2) < m <= 8 * kRegs, padding the rest of the network. Masked loads
// read only the lanes < m (the rest come from the padding), so nothing past the list is touched.
template <int kRegs>
inline void sortPartial(uint64_t* keys, int m) {
  const V8 pad = _mm512_set1_epi64(kPad);
  V8 r[kRegs];
  for (int j = 0; j < kRegs; ++j)
    r[j] = _mm512_mask_loadu_epi64(pad, laneMask(m - kLanes * j), keys + kLanes * j);
  sortRegs<kRegs>(r);
  storePartial<kRegs>(keys, r, m);
}

// Sorts 1 < m <= 4 keys in one ymm: merges of width 2 and 4.
inline void sortQuad(uint64_t* keys, int m) {
  V4 v = _mm256_mask_loadu_epi64(_mm256_set1_epi64x(kPad), laneMask(m), keys);
  V4 p = _mm256_shuffle_epi32(v, _MM_PERM_BADC);
  v = _mm256_mask_max_epu64(_mm256_min_epu64(v, p), 0xA, v, p);
  p = _mm256_permute4x64_epi64(v, 0x1B);
  v = _mm256_mask_max_epu64(_mm256_min_epu64(v, p), 0xC, v, p);
  p = _mm256_shuffle_epi32(v, _MM_PERM_BADC);
  v = _mm256_mask_max_epu64(_mm256_min_epu64(v, p), 0xA, v, p);
  storeTail(keys, v, m);
}

// Loads up to 8 keys of run[i, n), padded; i may be past n (an all-padding chunk).
inline V8 loadChunk(const uint64_t* run, int i, int n) {
  return _mm512_mask_loadu_epi64(_mm512_set1_epi64(kPad), laneMask(n - i), run + i);
}

// Merges sorted a[0, na) and b[0, nb) (both non-empty) into out, 8 keys at a time through a
// 16-key bitonic merge: the lower half is final, the upper half stays and meets the next chunk of
// whichever run has the smaller next key (Chhugani et al. 2008). Choosing that run is a
// data-dependent coin flip, so it is done with selects, not a branch.
void mergeRunsVector(const uint64_t* a, int na, const uint64_t* b, int nb, uint64_t* out) {
  const int total = na + nb;
  // r[0]: the chunk being output next; r[1]: the larger keys carried to the next step.
  V8 r[2] = {loadChunk(a, 0, na), loadChunk(b, 0, nb)};
  int ia = kLanes;
  int ib = kLanes;
  for (int written = 0;; written += kLanes) {
    mergeSorted<2>(r);
    const int left = total - written;
    if (left <= kLanes) {
      storeTail(out + written, r[0], left);
      return;
    }
    _mm512_storeu_si512(out + written, r[0]);
    // An exhausted run's next key reads as above every key, so the other run is chosen; once
    // both are exhausted the remaining keys are all in r[1].
    const uint64_t nextA = ia < na ? a[ia] : UINT64_MAX;
    const uint64_t nextB = ib < nb ? b[ib] : UINT64_MAX;
    if (nextA == UINT64_MAX && nextB == UINT64_MAX) {
      storeTail(out + written + kLanes, r[1], left - kLanes);
      return;
    }
    const bool takeA = nextA <= nextB;
    const uint64_t* run = takeA ? a : b;
    const int i = takeA ? ia : ib;
    r[0] = loadChunk(run, i, takeA ? na : nb);
    ia += takeA ? kLanes : 0;
    ib += takeA ? 0 : kLanes;
  }
}

}  // namespace

void blockSortAvx512(uint64_t* keys, int n) {
  int s = 0;
  for (; s + kBlockKeys <= n; s += kBlockKeys) sortFull<4>(keys + s);
  const int m = n - s;
  if (m > 16)
    sortPartial<4>(keys + s, m);
  else if (m > 8)
    sortPartial<2>(keys + s, m);
  else if (m > 4)
    sortPartial<1>(keys + s, m);
  else if (m > 1)
    sortQuad(keys + s, m);
}

void blockMergeSortAvx512(uint64_t* keys, int n, uint64_t* scratch) {
  // The first runs are 64 keys, 8 of AVX-512's 32 zmm registers, not the 32-key blocks of
  // blockSort: one merge pass fewer, which measured about 1.2x faster at 512 keys.
  constexpr int kRun = 2 * kBlockKeys;
  int s = 0;
  for (; s + kRun <= n; s += kRun) sortFull<8>(keys + s);
  if (n - s > kBlockKeys)
    sortPartial<8>(keys + s, n - s);
  else
    blockSortAvx512(keys + s, n - s);
  uint64_t* src = keys;
  uint64_t* dst = scratch;
  for (int width = kRun; width < n; width *= 2) {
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
