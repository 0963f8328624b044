#pragma once
// The CPU sort kernels for per-pixel fragment lists (namespace deepimage::sort), one header per
// family:
//  - ScalarSorts.h: insertion, merge, shell and heap sort and IMS, the per-interval candidates of
//    thesis chapter 4 (figure 4.10) and chapter 5's baselines;
//  - RegisterSort.h: RS, the unrolled insertion network of section 5.3 (listing 5.5), which BMA
//    instantiates per interval maximum;
//  - BlockSort.h: the register block sort of RBS (section 5.3), 32-key blocks sorted in SIMD
//    registers with run-time ISA dispatch, and blockMergeSort, which merges those blocks with
//    SIMD pairwise merge passes (the thesis's future-work "hierarchical merge passes");
//  - MergeBlocks.h: RBS's single k-way merge of the sorted blocks (listing 5.6), visiting keys
//    in order without writing them, and rbsSort;
//  - VqSort.h: the peer, Highway's vqsort, for comparison.
// All sort 64-bit keys ascending (Fragment::key(): front to back), in place, without allocating.
#include "sort/BlockSort.h"
#include "sort/MergeBlocks.h"
#include "sort/RegisterSort.h"
#include "sort/ScalarSorts.h"
#include "sort/VqSort.h"
