#pragma once
// The sort kernels against depth complexity (thesis Fig 3.12): each kernel sorts many random
// lists of n fragment keys, n from 1 to 1024, as a resolve would meet them; time per list.
#include <string>
#include <vector>

namespace deepimage::cli {

struct SortSweepPoint {
  std::string kernel;
  int n = 0;
  double nsPerList = 0.0;  // median over the repeats, the copy of the lists subtracted
};

std::vector<SortSweepPoint> measureSortKernels(int repeat);

}  // namespace deepimage::cli
