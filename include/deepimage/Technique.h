#pragma once
// Exact OIT resolve techniques (thesis chapters 4, 5 and 6.3), named as in the thesis:
// an allocation policy (BASE: one kernel sized for the deepest pixel; BMA: pixels grouped by
// depth-complexity interval, a kernel specialised for each interval's maximum) x a sort
// (IS insertion, IMS insertion or merge, RBS register block sort with a k-way merge, in a
// thread-local buffer (-L) or in place in LFB memory (RBS-G)) x optional PRESORT (coherent
// templates per 16x16 tile). Every technique is exact: its image equals the reference resolve's.
#include <cstdint>
#include <string>
#include <vector>

#include "deepimage/Image.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"

namespace deepimage {

enum class Allocation { Base, Bma };
// Vq is a peer, not a thesis technique: Highway's vqsort per pixel (BASE-VQ).
enum class SortKind { Insertion, InsertionMerge, RegisterBlockLocal, RegisterBlockGlobal, Std, Vq };

struct Technique {
  Allocation allocation = Allocation::Bma;
  SortKind sort = SortKind::RegisterBlockLocal;
  bool presort = false;

  std::string name() const;  // "BMA-RBS-L", "BASE-IS+PRESORT", ...
  friend bool operator==(const Technique&, const Technique&) = default;
};

// "BASE-IS", "BASE-IMS", "BASE-RBS-L", "RBS-G", "BMA-IS", "BMA-IMS", "BMA-RBS-L", "REFERENCE"
// (std::sort per pixel), "BASE-VQ" (Highway's vqsort per pixel, a peer), each optionally with
// "+PRESORT"; case-insensitive. Throws Error.
Technique parseTechnique(const std::string& name);
// The thesis's grid, in the order of its tables.
std::vector<Technique> allTechniques(bool withPresort);
// The peers' sorts in the same resolve: BASE-VQ.
std::vector<Technique> peerTechniques();

enum class CompositeOperator { Over, Under };

struct ResolveOptions {
  Technique technique;
  CompositeOperator op = CompositeOperator::Over;
  // Under only: stop a pixel once its remaining visibility drops below this (0: off, exact).
  float earlyExitVisibility = 0.0f;
  // MAX_FRAGS: keep at most this many (the nearest) fragments per pixel; 0 sizes BASE to the
  // next power of two at or above the peak depth complexity and drops nothing.
  uint32_t maxFrags = 0;
  int threads = 0;
};

struct ResolveStats {
  std::vector<StageTime> stages;
  uint32_t maxFrags = 0;  // the array size BASE used
  uint32_t peak = 0;
  uint64_t droppedPixels = 0;  // pixels over MAX_FRAGS
  uint64_t droppedFragments = 0;
  uint64_t presortedPixels = 0;  // sorted by a tile's template
  uint64_t sortedPixels = 0;     // non-empty pixels
  // BMA: pixels per interval, intervals 1-8, 9-16, 17-32, ...
  std::vector<uint64_t> intervalPixels;
  double totalMs() const;
};

// Resolves the captured LFB into an image over the background. RBS-G sorts inside LFB memory
// and so modifies it. Throws Error for combinations that cannot run (named in the message).
Image resolveLfb(Lfb& lfb, glm::vec4 background, const ResolveOptions& options,
                 ResolveStats* stats = nullptr);
// The same into an image the caller keeps from frame to frame (resized when it must be), as a
// renderer keeps its framebuffer.
void resolveLfb(Lfb& lfb, glm::vec4 background, const ResolveOptions& options, Image& out,
                ResolveStats* stats = nullptr);

// Depth-complexity intervals of BMA: 1-8 is interval 0, 9-16 is 1, 17-32 is 2, ...
inline uint32_t bmaInterval(uint32_t count) {
  uint32_t i = 0;
  for (uint32_t top = 8; top < count; top *= 2) ++i;
  return i;
}
inline uint32_t bmaIntervalMax(uint32_t interval) {
  return 8u << interval;
}

}  // namespace deepimage
