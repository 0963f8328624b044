#include "dof/HfrKernel.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace deepimage::dof {

HfrKernel::HfrKernel(float hardness) : mHardness(hardness) {
  mRamp.resize(size_t(kRampSteps + 1));
  for (size_t i = 0; i < mRamp.size(); ++i) mRamp[i] = ramp(float(i) / float(kRampSteps));
  // The lattice sum: sum over integer offsets (i, j) of ramp(|(i, j)| / r).
  mCounts.resize(size_t(kCountMaxRadius * kCountSteps + 1));
  for (size_t s = 0; s < mCounts.size(); ++s) {
    const double r = std::max(double(s) / kCountSteps, double(kMinRadius));
    const int n = int(std::ceil(r));
    double sum = 0.0;
    for (int j = -n; j <= n; ++j)
      for (int i = -n; i <= n; ++i) sum += ramp(float(std::sqrt(double(i * i + j * j)) / r));
    mCounts[s] = float(sum);
  }
  // The ramp on a fine grid over [-1, 1]^2; suffix sums give the quadrant masses.
  constexpr int kFine = 1024;
  std::vector<double> column(size_t(kFine + 1) * (kFine + 1), 0.0);
  const auto at = [&](int x, int y) -> double& { return column[size_t(y) * (kFine + 1) + x]; };
  for (int y = kFine - 1; y >= 0; --y)
    for (int x = kFine - 1; x >= 0; --x) {
      const double px = -1.0 + (x + 0.5) * 2.0 / kFine, py = -1.0 + (y + 0.5) * 2.0 / kFine;
      at(x, y) = ramp(float(std::sqrt(px * px + py * py))) + at(x + 1, y) + at(x, y + 1) -
                 at(x + 1, y + 1);
    }
  const double total = at(0, 0);
  mIntegral = float(total * 4.0 / (double(kFine) * kFine));
  mQuadrant.resize(size_t(kQuadrantSize) * kQuadrantSize);
  for (int j = 0; j < kQuadrantSize; ++j)
    for (int i = 0; i < kQuadrantSize; ++i) {
      const int x = i * kFine / (kQuadrantSize - 1), y = j * kFine / (kQuadrantSize - 1);
      mQuadrant[size_t(j) * kQuadrantSize + i] = float(at(x, y) / total);
    }
}

float HfrKernel::ramp(float d) const {
  const float linear = std::clamp(mHardness * (1.0f - d), 0.0f, 1.0f);
  constexpr float k2Pi = 2.0f * std::numbers::pi_v<float>;
  return linear - std::sin(linear * k2Pi) / k2Pi;
}

float HfrKernel::interiorCount(float r) const {
  const float s = r * kCountSteps;
  if (s >= float(mCounts.size() - 1)) return mIntegral * r * r;  // past the table: the limit
  const size_t i = size_t(s);
  const float t = s - float(i);
  return mCounts[i] + t * (mCounts[i + 1] - mCounts[i]);
}

float HfrKernel::quadrant(float a, float b) const {
  const auto grid = [](float v) {
    return std::clamp((v + 1.0f) * 0.5f * float(kQuadrantSize - 1), 0.0f, float(kQuadrantSize - 1));
  };
  const float gx = grid(a), gy = grid(b);
  const int x0 = std::min(int(gx), kQuadrantSize - 2), y0 = std::min(int(gy), kQuadrantSize - 2);
  const float tx = gx - float(x0), ty = gy - float(y0);
  const auto q = [&](int x, int y) { return mQuadrant[size_t(y) * kQuadrantSize + x]; };
  return (1.0f - ty) * ((1.0f - tx) * q(x0, y0) + tx * q(x0 + 1, y0)) +
         ty * ((1.0f - tx) * q(x0, y0 + 1) + tx * q(x0 + 1, y0 + 1));
}

float HfrKernel::discCount(float r, float dLeft, float dTop, float dRight, float dBottom) const {
  r = std::max(r, kMinRadius);
  const float count = interiorCount(r);
  // Pixel centres lie half a pixel inside the image's edges: the discs reach no further out.
  if (std::min({dLeft, dTop, dRight, dBottom}) + 0.5f >= r) return count;
  // The image as the rectangle of the pixels' squares, in units of r about the pixel's centre;
  // inclusion-exclusion of quadrants gives the mass of the ramp inside it.
  const float x0 = -(dLeft + 0.5f) / r, x1 = (dRight + 0.5f) / r;
  const float y0 = -(dTop + 0.5f) / r, y1 = (dBottom + 0.5f) / r;
  const float inside = quadrant(x0, y0) - quadrant(x1, y0) - quadrant(x0, y1) + quadrant(x1, y1);
  return count * std::max(inside, 1e-6f);
}

float levelBlend(float R, float b, bool bottomLevel, bool topLevel) {
  const float in = bottomLevel ? 1.0f : (R - b) / (1.0f - b);
  const float out = topLevel ? 1.0f : (2.0f - R) / (2.0f - 2.0f * b);
  return std::clamp(std::min(in, out), 0.0f, 1.0f);
}

}  // namespace deepimage::dof
