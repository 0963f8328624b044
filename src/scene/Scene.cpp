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
  // In double: hi - lo and its length overflow float for coordinates near 1e19 and beyond, and
  // no fixed floor on the radius may swallow a mesh 3e-5 across.
  const glm::dvec3 dlo(lo), dhi(hi);
  const glm::dvec3 centre = 0.5 * (dlo + dhi);
  double radius = 0.5 * glm::length(dhi - dlo);
  // A single point (or no geometry): some size, relative to where it is.
  if (!(radius > 0.0)) radius = std::max(1e-6 * glm::length(centre), 1e-6);
  Camera cam;
  cam.projection = Projection::Perspective;
  cam.fovYDegrees = 45.0f;
  // Far enough that the bounding sphere fits the vertical field of view, from slightly above.
  const double distance = radius / std::sin(glm::radians(0.5 * double(cam.fovYDegrees))) * 1.05;
  const glm::dvec3 dir = glm::normalize(glm::dvec3(0.35, 0.3, 1.0));
  cam.eye = glm::vec3(centre + dir * distance);
  cam.target = glm::vec3(centre);
  cam.up = glm::vec3(0.0f, 1.0f, 0.0f);
  cam.nearPlane = float(std::max(distance - radius * 1.1, distance * 1e-3));
  cam.farPlane = float(distance + radius * 1.1);
  return {viewName, cam};
}

}  // namespace deepimage
