#include "lfb/PrefixSum.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_scan.h>

#include <string>

#include "deepimage/Error.h"

namespace deepimage::lfb {

uint64_t exclusivePrefixSum(uint32_t* values, size_t count) {
  const uint64_t total = tbb::parallel_scan(
      tbb::blocked_range<size_t>(0, count, 1 << 14), uint64_t(0),
      [values](const tbb::blocked_range<size_t>& r, uint64_t sum, bool isFinal) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          const uint64_t v = values[i];
          if (isFinal) values[i] = uint32_t(sum);  // checked against the total below
          sum += v;
        }
        return sum;
      },
      [](uint64_t a, uint64_t b) { return a + b; });
  if (total > UINT32_MAX)
    throw Error("the frame has " + std::to_string(total) +
                " fragments, more than the 4,294,967,295 that 32-bit LFB offsets address");
  return total;
}

}  // namespace deepimage::lfb
