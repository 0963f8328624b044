#pragma once
// Scalar comparison sorts over 64-bit fragment keys: the per-interval candidates of thesis
// chapter 4 (section 4.4, figure 4.10: insertion, shell, heap and merge sort per BMA interval) and
// chapter 5's IMS baseline (insertion sort up to 32 keys, merge sort above, after [KLZ13]).
//
// Every kernel sorts `n` keys in place, ascending (front to back for Fragment::key()), accepts any
// uint64_t values and never allocates: merge sort takes a caller-provided scratch buffer of n
// keys, because the resolve sorts millions of short lists per frame and per-call allocation would
// dominate.
#include <cstdint>
#include <cstring>
#include <utility>

namespace deepimage::sort {

// Insertion sort with early termination (thesis listing 2.1, second variant): larger keys are
// shifted up and the inserted key is written once. O(n^2), but the fastest for short lists and
// O(n) for presorted input. Checking the first key up front lets the inner loop run without a
// bounds test.
inline void insertionSort(uint64_t* keys, int n) {
  for (int j = 1; j < n; ++j) {
    const uint64_t key = keys[j];
    int i = j;
    if (key < keys[0]) {
      for (; i > 0; --i) keys[i] = keys[i - 1];
    } else {
      for (; keys[i - 1] > key; --i) keys[i] = keys[i - 1];
    }
    keys[i] = key;
  }
}

namespace detail {

// Merges sorted a[0, na) and b[0, nb) into out. Branch-free selection: on random keys the
// comparison is a coin flip, and a mispredicted branch per key costs more than two adds.
inline void mergeRuns(const uint64_t* a, int na, const uint64_t* b, int nb, uint64_t* out) {
  int i = 0;
  int j = 0;
  while (i < na && j < nb) {
    const uint64_t x = a[i];
    const uint64_t y = b[j];
    const bool takeB = y < x;  // strict, so equal keys keep a's first (stable)
    *out++ = takeB ? y : x;
    i += int(!takeB);
    j += int(takeB);
  }
  if (i < na) std::memcpy(out, a + i, sizeof(uint64_t) * size_t(na - i));
  if (j < nb) std::memcpy(out, b + j, sizeof(uint64_t) * size_t(nb - j));
}

}  // namespace detail

// Insertion-sorted run length before bottom-up merging: short runs are where insertion sort beats
// merging (chapter 4), and 16 keeps the runs' O(n^2) cost small.
inline constexpr int kMergeSortRun = 16;

// Bottom-up merge sort: insertion-sorts runs of kMergeSortRun, then merges runs of doubling width,
// ping-ponging between keys and scratch (n keys, any contents, not aliasing keys).
inline void mergeSort(uint64_t* keys, int n, uint64_t* scratch) {
  if (n <= kMergeSortRun) {
    insertionSort(keys, n);
    return;
  }
  for (int s = 0; s < n; s += kMergeSortRun)
    insertionSort(keys + s, n - s < kMergeSortRun ? n - s : kMergeSortRun);
  uint64_t* src = keys;
  uint64_t* dst = scratch;
  for (int width = kMergeSortRun; width < n; width *= 2) {
    for (int lo = 0; lo < n; lo += 2 * width) {
      const int mid = lo + width < n ? lo + width : n;
      const int hi = lo + 2 * width < n ? lo + 2 * width : n;
      detail::mergeRuns(src + lo, mid - lo, src + mid, hi - mid, dst + lo);
    }
    std::swap(src, dst);
  }
  if (src != keys) std::memcpy(keys, src, sizeof(uint64_t) * size_t(n));
}

// Shell sort with Ciura's gaps (empirically the best known for small n), extended by x2.25
// beyond 1577 for the occasional deep pixel.
inline void shellSort(uint64_t* keys, int n) {
  static constexpr int kGaps[] = {1035711, 460316, 204585, 90927, 40412, 17961, 7983, 3548, 1577,
                                  701,     301,    132,    57,    23,    10,    4,    1};
  for (int gap : kGaps) {
    if (gap >= n) continue;
    for (int j = gap; j < n; ++j) {
      const uint64_t key = keys[j];
      int i = j;
      for (; i >= gap && keys[i - gap] > key; i -= gap) keys[i] = keys[i - gap];
      keys[i] = key;
    }
  }
}

namespace detail {

// Restores the max-heap property below `root` in heap[0, n).
inline void siftDown(uint64_t* heap, int root, int n) {
  const uint64_t key = heap[root];
  for (;;) {
    int child = 2 * root + 1;
    if (child >= n) break;
    if (child + 1 < n && heap[child + 1] > heap[child]) ++child;
    if (!(heap[child] > key)) break;
    heap[root] = heap[child];
    root = child;
  }
  heap[root] = key;
}

}  // namespace detail

// Heap sort: O(n log n) worst case and in place, but poor locality; one of chapter 4's candidates.
inline void heapSort(uint64_t* keys, int n) {
  for (int i = n / 2 - 1; i >= 0; --i) detail::siftDown(keys, i, n);
  for (int end = n - 1; end > 0; --end) {
    std::swap(keys[0], keys[end]);
    detail::siftDown(keys, 0, end);
  }
}

// The thesis's IMS (section 5.4, after [KLZ13]): insertion sort up to this many keys, merge sort
// beyond.
inline constexpr int kInsertionMergeThreshold = 32;

// Insertion-merge sort (IMS): insertion sort for n <= 32, merge sort above; scratch holds n keys.
inline void insertionMergeSort(uint64_t* keys, int n, uint64_t* scratch) {
  if (n <= kInsertionMergeThreshold)
    insertionSort(keys, n);
  else
    mergeSort(keys, n, scratch);
}

}  // namespace deepimage::sort
