#include "deepimage/Camera.h"

#include <glm/gtc/matrix_transform.hpp>

namespace deepimage {

glm::mat4 Camera::viewMatrix() const {
  return glm::lookAt(eye, target, up);
}

glm::mat4 Camera::projectionMatrix(float aspect) const {
  if (projection == Projection::Orthographic) {
    const float halfH = 0.5f * orthoHeight;
    const float halfW = halfH * aspect;
    return glm::ortho(-halfW, halfW, -halfH, halfH, nearPlane, farPlane);
  }
  return glm::perspective(glm::radians(fovYDegrees), aspect, nearPlane, farPlane);
}

}  // namespace deepimage
