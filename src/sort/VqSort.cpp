#include "sort/VqSort.h"

#include <hwy/contrib/sort/vqsort.h>

namespace deepimage::sort {

void vqSort(uint64_t* keys, int n) {
  if (n < 2) return;
  thread_local const hwy::Sorter sorter;
  sorter(keys, size_t(n), hwy::SortAscending());
}

}  // namespace deepimage::sort
