#pragma once
// Volume samples (ZBack > Z) of a deep OpenEXR pixel made into point samples by the rules of
// "Interpreting OpenEXR Deep Pixels": every volume sample is split at every sample boundary
// that falls inside it (alpha' = 1 - (1 - alpha)^r for a piece of relative length r, colour
// scaled with alpha), and pieces that then cover the same interval are merged (their optical
// depths -log(1 - alpha) add). What remains never overlaps, so compositing each piece at its
// front depth, in depth order, flattens the pixel exactly as OpenEXR defines it.
#include <cstdint>
#include <vector>

#include "deepimage/DeepExr.h"

namespace deepimage::io {

using deepimage::DeepSample;

// Replaces the samples of one pixel by non-overlapping ones; point samples pass unchanged. A
// piece that starts where a point sample sits is moved one float step back so the point stays
// in front of it, as its ZBack puts it. Throws std::length_error when the pixel would split
// into more than maxPieces pieces (a hostile file: n overlapping volumes can make n^2 pieces).
std::vector<DeepSample> tidyVolumeSamples(const std::vector<DeepSample>& samples,
                                          uint64_t maxPieces);

// A pixel made tidy as a deep merge leaves it: volume samples split as above, then sorted front
// to back (by Z, then ZBack), and samples over the same interval (point samples at one depth
// from different files) merged by the same rule. Throws std::length_error as above.
std::vector<DeepSample> tidyDeepPixel(std::vector<DeepSample> samples, uint64_t maxPieces);

// Front to back by Z, then ZBack, keeping the given order among equal ones (a renderer's
// order for fragments at one depth).
void sortSamples(std::vector<DeepSample>& samples);

}  // namespace deepimage::io
