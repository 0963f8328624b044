#include "deepimage/Scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace deepimage {

size_t Scene::triangleCount() const {
  size_t n = 0;
  for (const Instance& inst : instances) n += meshes[inst.mesh].triangleCount();
  return n;
}

const View* Scene::findView(const std::string& viewName) const {
  for (const View& v : views)
    if (v.name == viewName) return &v;
  return nullptr;
}

std::pair<glm::vec3, glm::vec3> Scene::bounds() const {
  glm::vec3 lo(std::numeric_limits<float>::max());
  glm::vec3 hi(std::numeric_limits<float>::lowest());
  bool any = false;
  for (const Instance& inst : instances) {
    const Mesh& mesh = meshes[inst.mesh];
    if (mesh.positions.empty()) continue;
    // Transform the mesh's own box: cheap and conservative.
    glm::vec3 mlo(std::numeric_limits<float>::max()), mhi(std::numeric_limits<float>::lowest());
    for (const glm::vec3& p : mesh.positions) {
      mlo = glm::min(mlo, p);
      mhi = glm::max(mhi, p);
    }
    for (int corner = 0; corner < 8; ++corner) {
      glm::vec3 c((corner & 1) ? mhi.x : mlo.x, (corner & 2) ? mhi.y : mlo.y,
                  (corner & 4) ? mhi.z : mlo.z);
      glm::vec3 w = glm::vec3(inst.transform * glm::vec4(c, 1.0f));
      lo = glm::min(lo, w);
      hi = glm::max(hi, w);
    }
    any = true;
  }
  if (!any) return {glm::vec3(0.0f), glm::vec3(0.0f)};
  return {lo, hi};
}

View Scene::framingView(const std::string& viewName) const {
  auto [lo, hi] = bounds();
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
  Camera cam;
  cam.projection = Projection::Perspective;
  cam.fovYDegrees = 45.0f;
  // Far enough that the bounding sphere fits the vertical field of view, from slightly above.
  const float distance = radius / std::sin(glm::radians(0.5f * cam.fovYDegrees)) * 1.05f;
  const glm::vec3 dir = glm::normalize(glm::vec3(0.35f, 0.3f, 1.0f));
  cam.eye = centre + dir * distance;
  cam.target = centre;
  cam.up = glm::vec3(0.0f, 1.0f, 0.0f);
  cam.nearPlane = std::max(distance - radius * 1.1f, distance * 1e-3f);
  cam.farPlane = distance + radius * 1.1f;
  return {viewName, cam};
}

}  // namespace deepimage
