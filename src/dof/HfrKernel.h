#pragma once
// HFR's per-disc weights (thesis section 8.5.5): the soft disc edge (eq 8.13), the fade between
// levels (eq 8.14) and the normalisation that spreads a disc's light over its area, the image's
// edges included: a lattice sum for the interior and a cached circle-square table for the edges.
#include <algorithm>
#include <vector>

namespace deepimage::dof {

class HfrKernel {
 public:
  explicit HfrKernel(float hardness);

  // Eq 8.13: the alpha of a disc at d = distance / radius (0 at d >= 1).
  float ramp(float d) const;
  // The same from a table (linear between 1/1024 steps), for the compositing pass.
  float rampTable(float d) const {
    const float s = std::max(d, 0.0f) * float(kRampSteps);
    if (s >= float(kRampSteps)) return 0.0f;
    const int i = int(s);
    return mRamp[size_t(i)] + (s - float(i)) * (mRamp[size_t(i + 1)] - mRamp[size_t(i)]);
  }
  // The number of same-size discs that reach a pixel whose centre is (dLeft, dTop, dRight,
  // dBottom) pixels from the image's edges: the lattice sum of ramp over the pixel centres in
  // the image, for a disc of radius r (pixels) centred on each of them.
  float discCount(float r, float dLeft, float dTop, float dRight, float dBottom) const;
  // The smallest radius a disc is given: half a pixel, so an in-focus disc covers its pixel.
  static constexpr float kMinRadius = 0.5f;

 private:
  float interiorCount(float r) const;      // the lattice sum over the whole plane
  float quadrant(float a, float b) const;  // fraction of the ramp's mass with x > a, y > b

  float mHardness;
  float mIntegral = 0.0f;    // the ramp over the unit disc: the lattice sum's limit / r^2
  std::vector<float> mRamp;  // ramp at d = i / kRampSteps
  static constexpr int kRampSteps = 1024;
  std::vector<float> mCounts;    // interiorCount at r = i / kCountSteps, up to kCountMaxRadius
  std::vector<float> mQuadrant;  // quadrant on a kQuadrantSize^2 grid over [-1, 1]^2
  static constexpr int kCountSteps = 16;
  static constexpr int kCountMaxRadius = 32;
  static constexpr int kQuadrantSize = 129;
};

// Eq 8.14 with R = r / CoC_t: fade in over [b, 1] and out over [1, 2]. Level 0 has no level
// below to fade from and the top level none above to fade into.
float levelBlend(float R, float b, bool bottomLevel, bool topLevel);

}  // namespace deepimage::dof
