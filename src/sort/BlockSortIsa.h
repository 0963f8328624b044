#pragma once
// The per-ISA block sort kernels behind blockSort (thesis section 5.3; see BlockSort.h), private
// to src/sort.
//
// This header must hold declarations only. BlockSortAvx2.cpp and BlockSortAvx512.cpp are compiled
// with -mavx2 / -mavx512f: any inline function or template they instantiated from a shared header
// would be emitted with those instructions as a COMDAT copy, and the linker could pick that copy
// for callers on a CPU without them. So the SIMD files include nothing of ours but this.
#include <cstdint>

namespace deepimage::sort::detail {

void blockSortScalar(uint64_t* keys, int n);
#if DEEPIMAGE_SORT_X86
void blockSortAvx2(uint64_t* keys, int n);
void blockSortAvx512(uint64_t* keys, int n);
#endif

}  // namespace deepimage::sort::detail
