#pragma once
// The fragments of a deep mipmap level while its pixel is built (thesis 7.6): what a connected
// group averages to, how two fragments merge (eq 7.8-7.10 for 2D sampling, 7.11-7.14 for 3D),
// and the fixed array of a pixel that merges its best adjacent pair when it overflows and
// merges fragments closer than eq 7.7 once the tile's groups are in.
#include <bit>
#include <cstdint>
#include <glm/glm.hpp>

namespace deepimage::mipmap {

// 2D: the level is read front-on; coverage becomes alpha, single-fragment groups stay.
// 3D: the level is read from any direction; area-weighted colour, singles are dropped.
enum class SamplingMode { TwoD, ThreeD };

struct MergeFragment {
  float depth = 0.0f;
  // 2D: premultiplied linear RGBA over the fragment's mask (coverage goes into alpha only when
  // the level is written). 3D: straight linear RGB and alpha.
  glm::vec4 colour{0.0f};
  glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit, eye space
  uint32_t weight = 0;                 // the level-0 fragments it stands for
  uint8_t mask = 0;                    // 4-bit coverage of the tile's slots (TileSweep.h)

  int coverage() const { return std::popcount(unsigned(mask)); }
};

// Eq 7.14: the surface a fragment stands for, in tile slots: its coverage over |n_z| (a
// surface at a grazing angle covers more than its footprint). |n_z| is bounded below by
// minNz, as n_z vanishes at silhouettes.
float surfaceArea(const MergeFragment& f, float minNz);

// Merges two fragments of one pixel, front the nearer. 2D: eq 7.8 on premultiplied colour
// (where only one covers, its colour; where both do, front over back), mask union (7.10).
// 3D: colour weighted by alpha x surface area (7.11, 7.13), alpha from the total
// transmittance (7.12). Both: depth and normal weighted by the level-0 fragments each stands
// for (at level 1 these are eq 7.9's coverage counts), weights summed.
MergeFragment mergePair(SamplingMode mode, const MergeFragment& front, const MergeFragment& back,
                        float minNz);

struct PixelMergeRules {
  SamplingMode mode = SamplingMode::TwoD;
  int capacity = 16;  // fragments a pixel keeps (at most PixelFragments::kMaxCapacity)
  // One output pixel's eye-space size at depth d: pixelSize + pixelSizePerDepth * d (the
  // second is zero for an orthographic capture). Eq 7.7's threshold and the overflow cost's
  // length unit.
  float pixelSize = 1.0f;
  float pixelSizePerDepth = 0.0f;
  float closeFactor = 1.0f;  // eq 7.7: merge when the depth gap is under this many pixel sizes
  float fullWeight = 1.0f;   // the level-0 fragments of one full output pixel (4^level)
  float minNz = 0.125f;      // surfaceArea's bound on |n_z|

  float pixelAt(float depth) const { return pixelSize + pixelSizePerDepth * depth; }
};

// One output pixel's fixed array, kept sorted by depth.
class PixelFragments {
 public:
  static constexpr int kMaxCapacity = 16;

  explicit PixelFragments(const PixelMergeRules& rules) : mRules(rules) {}

  // Inserts in depth order; past capacity the adjacent pair of least cost merges (after
  // adaptive transparency: the depth gap and colour difference, weighted by how visible the
  // pair is in 2D, plus the pair's weight, so light fragments merge before heavy ones).
  void add(const MergeFragment& f);
  void clear() { mSize = 0; }
  // Eq 7.7, front to back: a fragment closer than closeFactor output pixels (at the pair's
  // mean depth) to the one before merges into it.
  void mergeClose();

  int size() const { return mSize; }
  const MergeFragment& operator[](int i) const { return mFragments[i]; }

  // The cost of merging fragments i and i + 1, given the transmittance in front of i.
  float mergeCost(int i, float visibility) const;

 private:
  void mergeAt(int i);  // i and i + 1 become one at i

  PixelMergeRules mRules;
  // One array serves a row of tiles (clear() between them), not set up again for each tile.
  MergeFragment mFragments[kMaxCapacity + 1];
  int mSize = 0;
};

}  // namespace deepimage::mipmap
