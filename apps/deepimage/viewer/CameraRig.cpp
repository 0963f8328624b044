#include "CameraRig.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace deepimage::viewer {
namespace {

// Pitch stops this far (radians) short of the up axis, where the look-at basis degenerates.
constexpr float kPitchMargin = 0.02f;

// dir turned by yaw about up, then by pitch about the right axis, kept off the up axis.
glm::vec3 turned(glm::vec3 dir, glm::vec3 up, glm::vec2 turn) {
  up = glm::normalize(up);
  dir = glm::vec3(glm::rotate(glm::mat4(1.0f), -turn.x, up) * glm::vec4(dir, 0.0f));
  const float angle = std::acos(std::clamp(glm::dot(glm::normalize(dir), up), -1.0f, 1.0f));
  const float pitch =
      std::clamp(turn.y, angle - (glm::pi<float>() - kPitchMargin), angle - kPitchMargin);
  const glm::vec3 right = glm::normalize(glm::cross(dir, up));
  return glm::vec3(glm::rotate(glm::mat4(1.0f), pitch, right) * glm::vec4(dir, 0.0f));
}

}  // namespace

CameraRig::CameraRig(const Camera& start) : mStart(start), mCamera(start) {
  mUnitsPerSecond = std::max(glm::length(start.target - start.eye) * 0.2f, 1e-3f);
}

bool CameraRig::apply(const CameraMotion& m) {
  const Camera before = mCamera;
  Camera& c = mCamera;
  const glm::vec3 offset = c.target - c.eye;
  const float distance = glm::length(offset);
  const glm::vec3 forward = offset / distance;
  const glm::vec3 up = glm::normalize(c.up);
  const glm::vec3 right = glm::normalize(glm::cross(forward, up));
  const float step = mUnitsPerSecond * m.speed * m.seconds;
  if (mode == CameraMode::Fly) {
    // The target moves with the eye, a fixed distance ahead: the orbit picks up from there.
    const glm::vec3 dir = m.turn == glm::vec2(0.0f) ? forward : turned(forward, up, m.turn);
    c.eye += step * (m.move.x * right + m.move.y * up + m.move.z * forward);
    c.target = c.eye + dir * distance;
  } else {
    // A/D and Q/E turn around the target, a radian a second at speed 1.
    const glm::vec2 turn = m.turn + glm::vec2(m.move.x, -m.move.y) * (m.speed * m.seconds);
    const glm::vec3 dir = turn == glm::vec2(0.0f) ? forward : turned(forward, up, turn);
    float d = distance - step * m.move.z;
    d *= std::pow(0.9f, m.zoom);
    d = std::max(d, 1e-3f);
    c.eye = c.target - dir * d;
  }
  return c.eye != before.eye || c.target != before.target;
}

Camera interpolate(const Camera& a, const Camera& b, float t) {
  if (t <= 0.0f) return a;
  if (t >= 1.0f) return b;
  Camera c = b;
  c.eye = glm::mix(a.eye, b.eye, t);
  c.target = glm::mix(a.target, b.target, t);
  c.fovYDegrees = a.fovYDegrees + (b.fovYDegrees - a.fovYDegrees) * t;
  return c;
}

}  // namespace deepimage::viewer
