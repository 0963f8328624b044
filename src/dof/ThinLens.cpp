#include "deepimage/ThinLens.h"

#include <cmath>

#include "deepimage/Error.h"

namespace deepimage {

std::string validateDofSetting(const DofSetting& s) {
  auto bad = [](float v) { return !std::isfinite(v) || v <= 0.0f; };
  if (bad(s.focusDistance)) return "focus distance must be a positive number";
  if (bad(s.sensorHeight)) return "sensor height must be a positive number";
  if (!s.fNumber && !s.apertureDiameter) return "needs an f-number or an aperture diameter";
  if (s.fNumber && bad(*s.fNumber)) return "f-number must be a positive number";
  if (s.apertureDiameter && (!std::isfinite(*s.apertureDiameter) || *s.apertureDiameter < 0.0f))
    return "aperture diameter must be zero or positive";
  return {};
}

ThinLens::ThinLens(const DofSetting& s, float fovYDegrees, int viewportHeight) {
  if (const std::string problem = validateDofSetting(s); !problem.empty()) throw Error(problem);
  if (!(fovYDegrees > 0.0f && fovYDegrees < 180.0f) || viewportHeight <= 0)
    throw Error("thin lens: needs a field of view in (0, 180) degrees and a positive height");
  // In double: v0 is tiny beside F and 1/f sums terms of very different size.
  const double tanHalf = std::tan(double(fovYDegrees) * M_PI / 360.0);
  const double F = s.focusDistance;
  const double v0 = double(s.sensorHeight) / (2.0 * tanHalf);  // eq 8.1
  const double f = 1.0 / (1.0 / F + 1.0 / v0);                 // eq 8.2 with u = F
  const double A = s.apertureDiameter ? double(*s.apertureDiameter) : f / double(*s.fNumber);
  mAperture = float(A);
  mFocus = s.focusDistance;
  mImageDistance = float(v0);
  mFocalLength = float(f);
  mScale = float(A * double(viewportHeight) / (2.0 * F * tanHalf));  // eq 8.6
}

}  // namespace deepimage
