#pragma once
// A ground plane y = -1 under a perspective camera at the origin looking down -z: every pixel's
// eye ray has a closed-form hit, which the clipping and interpolation tests compare against.
#include <cmath>
#include <optional>

#include "TestScenes.h"

namespace deepimage::test {

struct GroundPlane {
  static constexpr int kW = 120;
  static constexpr int kH = 100;
  static constexpr float kFovY = 60.0f;
  float nearPlane = 0.5f;
  float farPlane = 100.0f;

  View view() const {
    View v;
    v.camera.eye = glm::vec3(0.0f);
    v.camera.target = glm::vec3(0.0f, 0.0f, -1.0f);
    v.camera.fovYDegrees = kFovY;
    v.camera.nearPlane = nearPlane;
    v.camera.farPlane = farPlane;
    return v;
  }

  // The eye-space hit of pixel (x, y) (row 0 at the top) with the plane, if in front.
  static std::optional<glm::vec3> hit(int x, int y, float offsetY = 0.0f) {
    const float t = std::tan(0.5f * kFovY * 3.14159265358979f / 180.0f);
    const float aspect = float(kW) / float(kH);
    const float ndcX = (float(x) + 0.5f) / float(kW) * 2.0f - 1.0f;
    const float ndcY = 1.0f - (float(y) + 0.5f + offsetY) / float(kH) * 2.0f;
    const glm::vec3 d(ndcX * t * aspect, ndcY * t, -1.0f);
    if (d.y >= 0.0f) return std::nullopt;
    return d * (-1.0f / d.y);
  }

  // A quad on the plane spanning x in [x0, x1] and z in [z0, z1] with uv mapping x and z
  // linearly onto [0, 1].
  static Scene quad(float x0, float x1, float z0, float z1) {
    Scene s =
        triangleScene({{x0, -1, z0}, {x1, -1, z0}, {x1, -1, z1}, {x0, -1, z1}}, {0, 1, 2, 0, 2, 3});
    s.meshes[0].uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    return s;
  }
};

}  // namespace deepimage::test
