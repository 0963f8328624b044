#pragma once
// The viewer's two cameras over one look-at Camera: fly (the eye moves, WASD along the view,
// the mouse turns it) and orbit (the eye circles the target, the mouse turns it around, the
// wheel moves it in). Both keep the starting view's up, field of view and clip planes, as
// `render --eye --target` does, so a viewer frame and a render of the same camera agree.
#include "deepimage/Camera.h"

namespace deepimage::viewer {

enum class CameraMode { Fly, Orbit };

struct CameraMotion {
  glm::vec3 move{0.0f};  // fly: right, up, forward in [-1, 1]; orbit: z moves in and out
  glm::vec2 turn{0.0f};  // radians: yaw (about up), pitch
  float zoom = 0.0f;     // orbit: wheel steps, positive moves in
  float seconds = 0.0f;  // how long the keys were held
  float speed = 1.0f;    // a multiplier (shift)
};

class CameraRig {
 public:
  explicit CameraRig(const Camera& start);

  const Camera& camera() const { return mCamera; }
  void setCamera(const Camera& camera) { mCamera = camera; }
  void reset() { mCamera = mStart; }
  CameraMode mode = CameraMode::Fly;
  // World units a second at speed 1: a fifth of the starting eye-to-target distance.
  float unitsPerSecond() const { return mUnitsPerSecond; }

  // Returns whether the camera changed.
  bool apply(const CameraMotion& motion);

 private:
  Camera mStart;
  Camera mCamera;
  float mUnitsPerSecond = 1.0f;
};

// The camera between two keyframes, t in [0, 1]: eye, target and field of view linearly.
Camera interpolate(const Camera& a, const Camera& b, float t);

}  // namespace deepimage::viewer
