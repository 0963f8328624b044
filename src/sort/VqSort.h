#pragma once
// A peer kernel: Google Highway's vqsort (vectorized quicksort, run-time ISA dispatch) on the
// same 64-bit fragment keys, so per-pixel vqsort is compared with our kernels on the same lists
// (technique BASE-VQ and the micro-benchmarks). Highway 1.0's hwy::Sorter owns a buffer, so one
// is kept per thread rather than made per call.
#include <cstdint>

namespace deepimage::sort {

// Sorts keys[0, n) ascending in place with vqsort.
void vqSort(uint64_t* keys, int n);

}  // namespace deepimage::sort
