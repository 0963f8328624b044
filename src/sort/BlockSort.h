#pragma once
// Register block sort, the first half of the thesis's RBS (section 5.3, figure 5.2): keys are
// partitioned into blocks of kBlock = 32 (the thesis's MAX_REGISTERS) and each block is sorted
// entirely in registers; mergeBlocks (MergeBlocks.h) then does the k-way merge of listing 5.6.
//
// On the GPU the block sort is RS, an unrolled insertion network (RegisterSort.h). On the CPU the
// registers are vector registers, so the SIMD paths sort a block with bitonic networks instead
// (AVX-512: 4 zmm x 8 keys; AVX2: 8 ymm x 4 keys), and registerSort<32> remains the scalar path.
// The thesis's objection to networks was their fixed size; here a partial block is padded only up
// to the next size class (4, 8, 16 or 32 keys), so a short list never pays for the 32-network.
//
// The path is chosen at run time from the CPU (first use), can be overridden with the environment
// variable DEEPIMAGE_SORT_ISA=scalar|avx2|avx512, and tests and benchmarks can force one.
//
// Precondition for every path: keys < 2^63 (true for every Fragment::key(), whose top bit is a
// positive float's sign). AVX2 only compares signed 64-bit lanes, and the padding is INT64_MAX.
#include <cstdint>

namespace deepimage::sort {

// Keys per block: the thesis's MAX_REGISTERS, and 4 zmm / 8 ymm registers of keys.
inline constexpr int kBlock = 32;

// Lists of at most this many keys are sorted inline, without the call to the SIMD kernel: one
// branch-free compare-exchange. Measured on Zen 4 with fresh (unmemorisable) lists, the vector
// networks beat the inlined scalar registerSort<4> from n = 3 on (0.8 vs 0.3 G keys/s), since RS's
// branches mispredict.
inline constexpr int kBlockSortScalarMax = 2;

enum class Isa : uint8_t { Scalar, Avx2, Avx512 };

const char* isaName(Isa isa);
// Whether this CPU (and this build) can run the path. Scalar always can.
bool isaSupported(Isa isa);
// The fastest supported path.
Isa bestIsa();
// The path blockSort(keys, n) uses now.
Isa activeIsa();
// Makes blockSort(keys, n) use `isa` from now on; returns false and changes nothing if the CPU
// cannot run it. Not meant to be called while other threads sort.
bool forceIsa(Isa isa);
// Back to the default: DEEPIMAGE_SORT_ISA if set and supported, else bestIsa().
void resetIsa();

namespace detail {
using BlockSortFn = void (*)(uint64_t* keys, int n);
using BlockMergeSortFn = void (*)(uint64_t* keys, int n, uint64_t* scratch);
BlockSortFn activeBlockSort();
BlockMergeSortFn activeBlockMergeSort();
}  // namespace detail

// Sorts each consecutive block of kBlock keys of keys[0, n) in place, ascending; the last block
// may be partial. Runs `isa`'s kernel exactly (no scalar shortcut for tiny n), which is what
// tests and benchmarks want; `isa` must be supported.
void blockSort(uint64_t* keys, int n, Isa isa);

namespace detail {
// Sorts n <= 2 keys; min/max rather than a compare-and-swap branch, which mispredicts.
inline void sortTiny(uint64_t* keys, int n) {
  if (n == 2) {
    const uint64_t a = keys[0];
    const uint64_t b = keys[1];
    keys[0] = a < b ? a : b;
    keys[1] = a < b ? b : a;
  }
}
}  // namespace detail

// Same, with the active path.
inline void blockSort(uint64_t* keys, int n) {
  if (n <= kBlockSortScalarMax) return detail::sortTiny(keys, n);
  detail::activeBlockSort()(keys, n);
}

// Register block sort with hierarchical merge passes: blockSort, then bottom-up passes that merge
// pairs of sorted runs (32, 64, 128, ... keys) between keys and scratch (n keys), so keys[0, n)
// ends fully sorted. The thesis leaves "hierarchical merge passes when k becomes too big for a
// single merge" to future work (section 5.5); on a CPU the SIMD paths merge through a 16-key
// bitonic network in registers, 8 keys per step, which is several times faster than the single
// k-way merge (mergeBlocks) once there are more than two blocks. The scalar path merges
// branch-free like mergeSort. Same preconditions as blockSort.
void blockMergeSort(uint64_t* keys, int n, uint64_t* scratch, Isa isa);

inline void blockMergeSort(uint64_t* keys, int n, uint64_t* scratch) {
  if (n <= kBlockSortScalarMax) return detail::sortTiny(keys, n);
  detail::activeBlockMergeSort()(keys, n, scratch);
}

}  // namespace deepimage::sort
