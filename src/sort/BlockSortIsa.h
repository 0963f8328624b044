#pragma once
// The per-ISA kernels behind blockSort and blockMergeSort (thesis section 5.3; see BlockSort.h),
// private to src/sort.
//
// This header must hold declarations and constants only. BlockSortAvx2.cpp and BlockSortAvx512.cpp
// are compiled with -mavx2 / -mavx512f: any inline function or template they instantiated from a
// shared header would be emitted with those instructions as a COMDAT copy, and the linker could
// pick that copy for callers on a CPU without them. So the SIMD files include nothing of ours but
// this.
#include <cstdint>

namespace deepimage::sort::detail {

// kBlock (BlockSort.h), which the SIMD files cannot include.
inline constexpr int kBlockKeys = 32;

void blockSortScalar(uint64_t* keys, int n);
void blockMergeSortScalar(uint64_t* keys, int n, uint64_t* scratch);
#if DEEPIMAGE_SORT_X86
void blockSortAvx2(uint64_t* keys, int n);
void blockMergeSortAvx2(uint64_t* keys, int n, uint64_t* scratch);
void blockSortAvx512(uint64_t* keys, int n);
void blockMergeSortAvx512(uint64_t* keys, int n, uint64_t* scratch);
#endif

}  // namespace deepimage::sort::detail
