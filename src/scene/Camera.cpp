#include "deepimage/Camera.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace deepimage {

glm::mat4 Camera::viewMatrix() const {
  const glm::mat4 view = glm::lookAt(eye, target, up);
  bool finite = true;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) finite = finite && std::isfinite(view[c][r]);
  if (finite) return view;
  // Eyes beyond about 1e19 overflow lookAt's squared lengths in float; the matrix itself fits.
  return glm::mat4(glm::lookAt(glm::dvec3(eye), glm::dvec3(target), glm::dvec3(up)));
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
