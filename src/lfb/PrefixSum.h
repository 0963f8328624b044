#pragma once
// Parallel prefix sums (thesis section 3.4, [LF80]) over per-pixel counts, in place.
#include <cstddef>
#include <cstdint>

namespace deepimage::lfb {

// values[i] becomes the sum of values[0 .. i) and the total is returned. Throws Error when the
// total does not fit the 32-bit offsets the LFB uses (as on the GPU).
uint64_t exclusivePrefixSum(uint32_t* values, size_t count);

}  // namespace deepimage::lfb
