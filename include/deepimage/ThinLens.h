#pragma once
// The thin-lens camera of thesis section 8.3: an aperture, a focus distance and the signed
// circle of confusion (CoC) in pixels, with the field of view held fixed to the pinhole's
// projection (eq 8.1-8.7). Negative CoC is in front of the focus plane, positive behind.
#include "deepimage/DofSetting.h"

namespace deepimage {

class ThinLens {
 public:
  // fovYDegrees: the fixed vertical field of view; viewportHeight: Vh in pixels.
  ThinLens(const DofSetting& setting, float fovYDegrees, int viewportHeight);

  float apertureDiameter() const { return mAperture; }
  float focusDistance() const { return mFocus; }
  // Eq 8.1-8.2: the image distance v0 and the focal length f that focus at F with the FOV fixed.
  float imageDistance() const { return mImageDistance; }
  float focalLength() const { return mFocalLength; }
  // Eq 8.6: the signed CoC diameter c in pixels of a point at eye-space depth u (> 0).
  float cocDiameter(float u) const { return mScale * (u - mFocus) / u; }
  // Eq 8.7: the signed CoC radius r = c / 2 in pixels.
  float cocRadius(float u) const { return 0.5f * cocDiameter(u); }

 private:
  float mAperture;
  float mFocus;
  float mImageDistance;
  float mFocalLength;
  float mScale;  // A Vh / (2 F tan(theta / 2)): the constant bracket of eq 8.6
};

}  // namespace deepimage
