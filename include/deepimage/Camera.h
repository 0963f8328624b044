#pragma once
// A named view of a scene: a look-at camera with a perspective or orthographic projection.
// Matrices follow OpenGL conventions (right-handed eye space looking down -z, clip z in [-w, w]).
#include <glm/glm.hpp>
#include <optional>
#include <string>

#include "deepimage/DofSetting.h"

namespace deepimage {

enum class Projection { Perspective, Orthographic };

struct Camera {
  Projection projection = Projection::Perspective;
  glm::vec3 eye{0.0f, 0.0f, 5.0f};
  glm::vec3 target{0.0f, 0.0f, 0.0f};
  glm::vec3 up{0.0f, 1.0f, 0.0f};
  float fovYDegrees = 60.0f;  // perspective: vertical field of view
  float orthoHeight = 2.0f;   // orthographic: world-space height of the view volume
  float nearPlane = 0.1f;
  float farPlane = 100.0f;

  glm::mat4 viewMatrix() const;
  glm::mat4 projectionMatrix(float aspect) const;
};

struct View {
  std::string name;
  Camera camera;
  std::optional<DofSetting> dof;  // the view's depth of field, where the scene names one
};

}  // namespace deepimage
