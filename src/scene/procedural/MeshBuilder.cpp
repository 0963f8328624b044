#include "scene/procedural/MeshBuilder.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_inverse.hpp>
#include <limits>

namespace deepimage::procedural {

namespace {

constexpr float kTwoPi = 6.28318530718f;

glm::vec3 safeNormalize(const glm::vec3& v, const glm::vec3& fallback) {
  const float len2 = glm::dot(v, v);
  return len2 > 1e-24f ? v / std::sqrt(len2) : fallback;
}

}  // namespace

void orthonormalBasis(const glm::vec3& n, glm::vec3& tangent, glm::vec3& bitangent) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  tangent = glm::vec3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  bitangent = glm::vec3(b, sign + n.y * n.y * a, -n.y);
}

MeshBuilder::MeshBuilder(std::string name, uint32_t material) {
  mMesh.name = std::move(name);
  mMesh.material = material;
}

namespace {

// Room for `extra` more elements, growing geometrically: primitives reserve before appending,
// and exact reservations would reallocate on every call.
template <typename T>
void reserveMore(std::vector<T>& v, size_t extra) {
  const size_t needed = v.size() + extra;
  if (needed > v.capacity()) v.reserve(std::max(needed, 2 * v.capacity()));
}

}  // namespace

void MeshBuilder::reserve(size_t vertices, size_t triangles) {
  reserveMore(mMesh.positions, vertices);
  reserveMore(mMesh.normals, vertices);
  reserveMore(mMesh.uvs, vertices);
  reserveMore(mMesh.indices, 3 * triangles);
}

uint32_t MeshBuilder::addVertex(const glm::vec3& position, const glm::vec3& normal,
                                const glm::vec2& uv) {
  const auto index = static_cast<uint32_t>(mMesh.positions.size());
  mMesh.positions.push_back(position);
  mMesh.normals.push_back(safeNormalize(normal, glm::vec3(0.0f, 1.0f, 0.0f)));
  mMesh.uvs.push_back(uv);
  return index;
}

void MeshBuilder::addTriangle(uint32_t a, uint32_t b, uint32_t c) {
  mMesh.indices.push_back(a);
  mMesh.indices.push_back(b);
  mMesh.indices.push_back(c);
}

void MeshBuilder::addQuadIndices(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  addTriangle(a, b, c);
  addTriangle(a, c, d);
}

void MeshBuilder::addGrid(const glm::vec3& corner, const glm::vec3& edgeU, const glm::vec3& edgeV,
                          int cellsU, int cellsV, glm::vec2 uvScale) {
  cellsU = std::max(cellsU, 1);
  cellsV = std::max(cellsV, 1);
  const glm::vec3 normal = safeNormalize(glm::cross(edgeU, edgeV), glm::vec3(0, 0, 1));
  const auto base = static_cast<uint32_t>(vertexCount());
  reserve(static_cast<size_t>(cellsU + 1) * (cellsV + 1), 2 * static_cast<size_t>(cellsU) * cellsV);
  for (int j = 0; j <= cellsV; ++j) {
    const float t = static_cast<float>(j) / static_cast<float>(cellsV);
    for (int i = 0; i <= cellsU; ++i) {
      const float s = static_cast<float>(i) / static_cast<float>(cellsU);
      addVertex(corner + s * edgeU + t * edgeV, normal, glm::vec2(s, t) * uvScale);
    }
  }
  const auto row = static_cast<uint32_t>(cellsU + 1);
  for (int j = 0; j < cellsV; ++j) {
    for (int i = 0; i < cellsU; ++i) {
      const uint32_t a = base + static_cast<uint32_t>(j) * row + static_cast<uint32_t>(i);
      addQuadIndices(a, a + 1, a + 1 + row, a + row);
    }
  }
}

void MeshBuilder::addBox(const glm::vec3& centre, const glm::vec3& halfX, const glm::vec3& halfY,
                         const glm::vec3& halfZ) {
  reserve(24, 12);
  const glm::vec3 axes[3] = {halfX, halfY, halfZ};
  for (int axis = 0; axis < 3; ++axis) {
    const glm::vec3& n = axes[axis];
    const glm::vec3& u = axes[(axis + 1) % 3];
    const glm::vec3& v = axes[(axis + 2) % 3];
    // The face normal is perpendicular to the face's own edges, pointing the way of n.
    glm::vec3 faceNormal = safeNormalize(glm::cross(u, v), n);
    if (glm::dot(faceNormal, n) < 0.0f) faceNormal = -faceNormal;
    for (float side : {1.0f, -1.0f}) {
      const glm::vec3 c = centre + side * n;
      const glm::vec3 fn = side * faceNormal;
      // Counter-clockwise seen from outside: swap the edge order on the negative side.
      const glm::vec3 e0 = side > 0.0f ? u : v;
      const glm::vec3 e1 = side > 0.0f ? v : u;
      const uint32_t a = addVertex(c - e0 - e1, fn, {0.0f, 0.0f});
      const uint32_t b = addVertex(c + e0 - e1, fn, {1.0f, 0.0f});
      const uint32_t d = addVertex(c + e0 + e1, fn, {1.0f, 1.0f});
      const uint32_t e = addVertex(c - e0 + e1, fn, {0.0f, 1.0f});
      addQuadIndices(a, b, d, e);
    }
  }
}

void MeshBuilder::addBox(const glm::vec3& lo, const glm::vec3& hi) {
  const glm::vec3 h = 0.5f * (hi - lo);
  addBox(0.5f * (lo + hi), {h.x, 0, 0}, {0, h.y, 0}, {0, 0, h.z});
}

void MeshBuilder::addBeam(const glm::vec3& a, const glm::vec3& b, float width, float height,
                          const glm::vec3& up) {
  const glm::vec3 axis = b - a;
  const glm::vec3 dir = safeNormalize(axis, glm::vec3(0, 1, 0));
  glm::vec3 across = glm::cross(up, dir);
  if (glm::dot(across, across) < 1e-8f) across = glm::cross(glm::vec3(1, 0, 0), dir);
  if (glm::dot(across, across) < 1e-8f) across = glm::cross(glm::vec3(0, 0, 1), dir);
  across = glm::normalize(across);
  const glm::vec3 upward = glm::cross(dir, across);
  addBox(0.5f * (a + b), 0.5f * width * across, 0.5f * height * upward, 0.5f * axis);
}

void MeshBuilder::addFrustum(const glm::vec3& a, const glm::vec3& b, float radiusA, float radiusB,
                             int sides, bool caps) {
  sides = std::max(sides, 3);
  const glm::vec3 axisVec = b - a;
  const float length = glm::length(axisVec);
  const glm::vec3 axis = safeNormalize(axisVec, glm::vec3(0, 1, 0));
  glm::vec3 t, bt;
  orthonormalBasis(axis, t, bt);
  reserve(2 * static_cast<size_t>(sides + 1) + (caps ? 2 * static_cast<size_t>(sides + 1) : 0),
          2 * static_cast<size_t>(sides) + (caps ? 2 * static_cast<size_t>(sides) : 0));
  const auto base = static_cast<uint32_t>(vertexCount());
  for (int s = 0; s <= sides; ++s) {
    const float angle = kTwoPi * static_cast<float>(s) / static_cast<float>(sides);
    const glm::vec3 radial = std::cos(angle) * t + std::sin(angle) * bt;
    // The slanted side's normal tilts towards the narrow end.
    const glm::vec3 normal = radial * length + axis * (radiusA - radiusB);
    const float u = static_cast<float>(s) / static_cast<float>(sides);
    addVertex(a + radiusA * radial, normal, {u, 0.0f});
    addVertex(b + radiusB * radial, normal, {u, 1.0f});
  }
  for (int s = 0; s < sides; ++s) {
    const uint32_t i = base + 2 * static_cast<uint32_t>(s);
    addQuadIndices(i, i + 2, i + 3, i + 1);
  }
  if (!caps) return;
  for (int end = 0; end < 2; ++end) {
    const glm::vec3 centre = end == 0 ? a : b;
    const float radius = end == 0 ? radiusA : radiusB;
    const glm::vec3 normal = end == 0 ? -axis : axis;
    if (radius <= 0.0f) continue;
    const uint32_t c = addVertex(centre, normal, {0.5f, 0.5f});
    const auto ring = static_cast<uint32_t>(vertexCount());
    for (int s = 0; s < sides; ++s) {
      const float angle = kTwoPi * static_cast<float>(s) / static_cast<float>(sides);
      const float ca = std::cos(angle), sa = std::sin(angle);
      addVertex(centre + radius * (ca * t + sa * bt), normal, {0.5f + 0.5f * ca, 0.5f + 0.5f * sa});
    }
    for (int s = 0; s < sides; ++s) {
      const uint32_t i0 = ring + static_cast<uint32_t>(s);
      const uint32_t i1 = ring + static_cast<uint32_t>((s + 1) % sides);
      if (end == 0) {
        addTriangle(c, i1, i0);
      } else {
        addTriangle(c, i0, i1);
      }
    }
  }
}

void MeshBuilder::addTube(std::span<const glm::vec3> path, float radius, int sides, bool caps) {
  const size_t n = path.size();
  if (n < 2) return;
  sides = std::max(sides, 3);
  const auto ringSize = static_cast<uint32_t>(sides + 1);
  reserve(n * ringSize + (caps ? 2 * static_cast<size_t>(sides + 1) : 0),
          2 * (n - 1) * static_cast<size_t>(sides) + (caps ? 2 * static_cast<size_t>(sides) : 0));

  auto segmentDir = [&](size_t i) {  // direction of segment i -> i + 1
    return safeNormalize(path[i + 1] - path[i], glm::vec3(0, 1, 0));
  };
  glm::vec3 tangent = segmentDir(0);
  glm::vec3 normal, binormal;
  orthonormalBasis(tangent, normal, binormal);
  const glm::vec3 firstTangent = tangent;
  glm::vec3 firstNormal = normal, firstBinormal = binormal;
  const auto base = static_cast<uint32_t>(vertexCount());
  float arc = 0.0f;
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) {
      arc += glm::length(path[i] - path[i - 1]);
      const glm::vec3 in = segmentDir(i - 1);
      const glm::vec3 out = i + 1 < n ? segmentDir(i) : in;
      tangent = safeNormalize(in + out, in);
      // Parallel transport: remove the new tangent's component and renormalise.
      normal = normal - glm::dot(normal, tangent) * tangent;
      if (glm::dot(normal, normal) < 1e-8f) orthonormalBasis(tangent, normal, binormal);
      normal = glm::normalize(normal);
      binormal = glm::cross(tangent, normal);
    }
    if (i == 0) {
      firstNormal = normal;
      firstBinormal = binormal;
    }
    for (int s = 0; s <= sides; ++s) {
      const float angle = kTwoPi * static_cast<float>(s) / static_cast<float>(sides);
      const glm::vec3 radial = std::cos(angle) * normal + std::sin(angle) * binormal;
      addVertex(path[i] + radius * radial, radial,
                {static_cast<float>(s) / static_cast<float>(sides), arc});
    }
  }
  for (size_t i = 0; i + 1 < n; ++i) {
    for (int s = 0; s < sides; ++s) {
      const uint32_t a = base + static_cast<uint32_t>(i) * ringSize + static_cast<uint32_t>(s);
      addQuadIndices(a, a + 1, a + 1 + ringSize, a + ringSize);
    }
  }
  if (!caps) return;
  const glm::vec3 lastTangent = safeNormalize(path[n - 1] - path[n - 2], firstTangent);
  for (int end = 0; end < 2; ++end) {
    const glm::vec3 centre = end == 0 ? path[0] : path[n - 1];
    const glm::vec3 capNormal = end == 0 ? -firstTangent : lastTangent;
    const glm::vec3 nrm = end == 0 ? firstNormal : normal;
    const glm::vec3 bin = end == 0 ? firstBinormal : binormal;
    const uint32_t c = addVertex(centre, capNormal, {0.5f, 0.5f});
    const auto ring = static_cast<uint32_t>(vertexCount());
    for (int s = 0; s < sides; ++s) {
      const float angle = kTwoPi * static_cast<float>(s) / static_cast<float>(sides);
      const float ca = std::cos(angle), sa = std::sin(angle);
      addVertex(centre + radius * (ca * nrm + sa * bin), capNormal,
                {0.5f + 0.5f * ca, 0.5f + 0.5f * sa});
    }
    for (int s = 0; s < sides; ++s) {
      const uint32_t i0 = ring + static_cast<uint32_t>(s);
      const uint32_t i1 = ring + static_cast<uint32_t>((s + 1) % sides);
      if (end == 0) {
        addTriangle(c, i1, i0);
      } else {
        addTriangle(c, i0, i1);
      }
    }
  }
}

void MeshBuilder::addTorus(const glm::vec3& centre, const glm::vec3& axis, float majorRadius,
                           float minorRadius, int majorSegments, int minorSegments) {
  majorSegments = std::max(majorSegments, 3);
  minorSegments = std::max(minorSegments, 3);
  const glm::vec3 up = safeNormalize(axis, glm::vec3(0, 1, 0));
  glm::vec3 x, y;
  orthonormalBasis(up, x, y);
  const auto row = static_cast<uint32_t>(minorSegments + 1);
  reserve(static_cast<size_t>(majorSegments + 1) * row,
          2 * static_cast<size_t>(majorSegments) * minorSegments);
  const auto base = static_cast<uint32_t>(vertexCount());
  for (int i = 0; i <= majorSegments; ++i) {
    const float u = static_cast<float>(i) / static_cast<float>(majorSegments);
    const glm::vec3 radial = std::cos(kTwoPi * u) * x + std::sin(kTwoPi * u) * y;
    for (int j = 0; j <= minorSegments; ++j) {
      const float v = static_cast<float>(j) / static_cast<float>(minorSegments);
      const glm::vec3 normal = std::cos(kTwoPi * v) * radial + std::sin(kTwoPi * v) * up;
      addVertex(centre + majorRadius * radial + minorRadius * normal, normal, {u, v});
    }
  }
  for (int i = 0; i < majorSegments; ++i) {
    for (int j = 0; j < minorSegments; ++j) {
      const uint32_t a = base + static_cast<uint32_t>(i) * row + static_cast<uint32_t>(j);
      addQuadIndices(a, a + row, a + row + 1, a + 1);
    }
  }
}

void MeshBuilder::addEllipsoidCap(const glm::vec3& centre, const glm::vec3& axis, float radius,
                                  float height, float maxPolar, int segments, int rings) {
  segments = std::max(segments, 3);
  rings = std::max(rings, 1);
  const glm::vec3 up = safeNormalize(axis, glm::vec3(0, 1, 0));
  glm::vec3 x, y;
  orthonormalBasis(up, x, y);
  const auto row = static_cast<uint32_t>(segments + 1);
  reserve(static_cast<size_t>(rings + 1) * row, 2 * static_cast<size_t>(rings) * segments);
  const auto base = static_cast<uint32_t>(vertexCount());
  for (int r = 0; r <= rings; ++r) {
    const float polar = maxPolar * static_cast<float>(r) / static_cast<float>(rings);
    const float sp = std::sin(polar), cp = std::cos(polar);
    for (int s = 0; s <= segments; ++s) {
      const float u = static_cast<float>(s) / static_cast<float>(segments);
      const glm::vec3 radial = std::cos(kTwoPi * u) * x + std::sin(kTwoPi * u) * y;
      const glm::vec3 p = centre + radius * sp * radial + height * cp * up;
      // The ellipsoid's gradient; at the pole it is the axis itself.
      const glm::vec3 normal = (sp / radius) * radial + (cp / height) * up;
      addVertex(p, normal, {u, polar / maxPolar});
    }
  }
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = base + static_cast<uint32_t>(r) * row + static_cast<uint32_t>(s);
      addQuadIndices(a, a + row, a + row + 1, a + 1);
    }
  }
}

void MeshBuilder::addSphere(const glm::vec3& centre, float radius, int segments, int rings) {
  addEllipsoidCap(centre, glm::vec3(0, 1, 0), radius, radius, 3.14159265359f, segments, rings);
}

void MeshBuilder::addAnnulus(const glm::vec3& centre, const glm::vec3& normal, float innerRadius,
                             float outerRadius, int segments) {
  segments = std::max(segments, 3);
  const glm::vec3 n = safeNormalize(normal, glm::vec3(0, 1, 0));
  glm::vec3 x, y;
  orthonormalBasis(n, x, y);
  const auto base = static_cast<uint32_t>(vertexCount());
  const float uvScale = 0.5f / outerRadius;
  if (innerRadius <= 0.0f) {
    reserve(static_cast<size_t>(segments) + 1, static_cast<size_t>(segments));
    addVertex(centre, n, {0.5f, 0.5f});
    for (int s = 0; s < segments; ++s) {
      const float angle = kTwoPi * static_cast<float>(s) / static_cast<float>(segments);
      const glm::vec2 c(std::cos(angle), std::sin(angle));
      addVertex(centre + outerRadius * (c.x * x + c.y * y), n, glm::vec2(0.5f) + 0.5f * c);
    }
    for (int s = 0; s < segments; ++s) {
      addTriangle(base, base + 1 + static_cast<uint32_t>(s),
                  base + 1 + static_cast<uint32_t>((s + 1) % segments));
    }
    return;
  }
  reserve(2 * static_cast<size_t>(segments), 2 * static_cast<size_t>(segments));
  for (int s = 0; s < segments; ++s) {
    const float angle = kTwoPi * static_cast<float>(s) / static_cast<float>(segments);
    const glm::vec2 c(std::cos(angle), std::sin(angle));
    const glm::vec3 radial = c.x * x + c.y * y;
    addVertex(centre + innerRadius * radial, n, glm::vec2(0.5f) + innerRadius * uvScale * c);
    addVertex(centre + outerRadius * radial, n, glm::vec2(0.5f) + outerRadius * uvScale * c);
  }
  for (int s = 0; s < segments; ++s) {
    const uint32_t i = base + 2 * static_cast<uint32_t>(s);
    const uint32_t j = base + 2 * static_cast<uint32_t>((s + 1) % segments);
    addQuadIndices(i, i + 1, j + 1, j);
  }
}

void MeshBuilder::append(const Mesh& other, const glm::mat4& transform) {
  const glm::mat3 normalMatrix = glm::inverseTranspose(glm::mat3(transform));
  const auto base = static_cast<uint32_t>(vertexCount());
  reserve(other.positions.size(), other.triangleCount());
  for (size_t i = 0; i < other.positions.size(); ++i) {
    const glm::vec3 p = glm::vec3(transform * glm::vec4(other.positions[i], 1.0f));
    const glm::vec3 n =
        i < other.normals.size() ? normalMatrix * other.normals[i] : glm::vec3(0, 1, 0);
    addVertex(p, n, i < other.uvs.size() ? other.uvs[i] : glm::vec2(0.0f));
  }
  for (uint32_t index : other.indices) mMesh.indices.push_back(base + index);
}

std::vector<glm::vec3> roundCorners(std::span<const glm::vec3> points, float radius,
                                    float arcStepRadians) {
  std::vector<glm::vec3> out;
  if (points.size() < 3) {
    out.assign(points.begin(), points.end());
    return out;
  }
  out.reserve(points.size() * 8);
  out.push_back(points[0]);
  for (size_t i = 1; i + 1 < points.size(); ++i) {
    const glm::vec3 p = points[i];
    const glm::vec3 toPrev = points[i - 1] - p;
    const glm::vec3 toNext = points[i + 1] - p;
    const float lenPrev = glm::length(toPrev), lenNext = glm::length(toNext);
    if (lenPrev < 1e-6f || lenNext < 1e-6f) continue;
    const glm::vec3 dPrev = toPrev / lenPrev, dNext = toNext / lenNext;
    const float cosAngle = glm::clamp(glm::dot(dPrev, dNext), -1.0f, 1.0f);
    const float interior = std::acos(cosAngle);  // angle between the two legs at the corner
    const float turn = 3.14159265359f - interior;
    if (turn < 1e-3f || interior < 1e-3f) {  // straight through, or a reversal: keep the point
      out.push_back(p);
      continue;
    }
    // Tangent distance from the corner for a fillet of the requested radius, clamped.
    const float tanHalf = std::tan(0.5f * interior);
    float tangentDist = radius / tanHalf;
    tangentDist = std::min({tangentDist, 0.5f * lenPrev, 0.5f * lenNext});
    const float r = tangentDist * tanHalf;
    const glm::vec3 start = p + dPrev * tangentDist;
    const glm::vec3 bisector = glm::normalize(dPrev + dNext);
    const glm::vec3 centre = p + bisector * (r / std::sin(0.5f * interior));
    const glm::vec3 from = start - centre;
    const glm::vec3 end = p + dNext * tangentDist;
    const glm::vec3 to = end - centre;
    const int steps = std::max(2, static_cast<int>(std::ceil(turn / arcStepRadians)));
    // Spherical interpolation between the two radii of the arc.
    const float sinTurn = std::sin(turn);
    for (int s = 0; s <= steps; ++s) {
      const float f = static_cast<float>(s) / static_cast<float>(steps);
      const glm::vec3 dir =
          (std::sin((1.0f - f) * turn) * from + std::sin(f * turn) * to) / sinTurn;
      out.push_back(centre + dir);
    }
  }
  out.push_back(points.back());
  return out;
}

uint32_t addMaterial(Scene& scene, std::string name, const glm::vec3& colour, float opacity,
                     int32_t texture) {
  Material material;
  material.name = std::move(name);
  material.baseColor = glm::vec4(colour, 1.0f);
  material.opacity = opacity;
  material.diffuseTexture = texture;
  scene.materials.push_back(std::move(material));
  return static_cast<uint32_t>(scene.materials.size() - 1);
}

uint32_t addMesh(Scene& scene, Mesh mesh) {
  scene.meshes.push_back(std::move(mesh));
  return static_cast<uint32_t>(scene.meshes.size() - 1);
}

void addInstance(Scene& scene, uint32_t mesh, const glm::mat4& transform,
                 std::optional<uint32_t> material) {
  Instance instance;
  instance.mesh = mesh;
  instance.transform = transform;
  instance.material = material;
  scene.instances.push_back(instance);
}

uint32_t addMeshInstance(Scene& scene, Mesh mesh) {
  const uint32_t index = addMesh(scene, std::move(mesh));
  addInstance(scene, index);
  return index;
}

View perspectiveView(std::string name, const glm::vec3& eye, const glm::vec3& target,
                     float fovYDegrees, float nearPlane, float farPlane, const glm::vec3& up) {
  View view;
  view.name = std::move(name);
  view.camera.projection = Projection::Perspective;
  view.camera.eye = eye;
  view.camera.target = target;
  view.camera.up = up;
  view.camera.fovYDegrees = fovYDegrees;
  view.camera.nearPlane = nearPlane;
  view.camera.farPlane = farPlane;
  return view;
}

View orthographicView(std::string name, const glm::vec3& eye, const glm::vec3& target, float height,
                      float nearPlane, float farPlane, const glm::vec3& up) {
  View view = perspectiveView(std::move(name), eye, target, 60.0f, nearPlane, farPlane, up);
  view.camera.projection = Projection::Orthographic;
  view.camera.orthoHeight = height;
  return view;
}

void fitDepthRange(Camera& camera, const std::pair<glm::vec3, glm::vec3>& bounds, float minNear) {
  const glm::vec3 forward = safeNormalize(camera.target - camera.eye, glm::vec3(0, 0, -1));
  float lo = std::numeric_limits<float>::max();
  float hi = std::numeric_limits<float>::lowest();
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec3 c((corner & 1) ? bounds.second.x : bounds.first.x,
                      (corner & 2) ? bounds.second.y : bounds.first.y,
                      (corner & 4) ? bounds.second.z : bounds.first.z);
    const float depth = glm::dot(c - camera.eye, forward);
    lo = std::min(lo, depth);
    hi = std::max(hi, depth);
  }
  const float margin = 0.01f * std::max(hi - lo, 1e-3f);
  camera.nearPlane = std::max(minNear, lo - margin);
  camera.farPlane = std::max(camera.nearPlane * 2.0f, hi + margin);
}

void setStandardLook(Scene& scene) {
  scene.light.direction = glm::normalize(glm::vec3(-0.4f, -1.0f, -0.6f));
  scene.light.color = glm::vec3(0.75f);
  scene.light.ambient = glm::vec3(0.35f);
  scene.background = glm::vec4(0.0134f, 0.0134f, 0.0153f, 1.0f);  // linear: sRGB 0.12, 0.13
  scene.defaultWidth = 1920;
  scene.defaultHeight = 1080;
}

glm::vec3 paletteColour(int index, float saturation, float value) {
  // Golden-angle hue steps never repeat and keep neighbours far apart.
  const float hue = std::fmod(0.11f + 0.61803398875f * static_cast<float>(index), 1.0f) * 6.0f;
  const float c = value * saturation;
  const float x = c * (1.0f - std::fabs(std::fmod(hue, 2.0f) - 1.0f));
  glm::vec3 rgb;
  switch (static_cast<int>(hue)) {
    case 0: rgb = {c, x, 0}; break;
    case 1: rgb = {x, c, 0}; break;
    case 2: rgb = {0, c, x}; break;
    case 3: rgb = {0, x, c}; break;
    case 4: rgb = {x, 0, c}; break;
    default: rgb = {c, 0, x}; break;
  }
  return rgb + glm::vec3(value - c);
}

}  // namespace deepimage::procedural
