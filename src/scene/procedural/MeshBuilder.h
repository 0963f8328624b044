#pragma once
// Shared building blocks for the procedural scenes: a MeshBuilder that appends primitives
// (grids, boxes, beams, cylinders, swept tubes, tori, domes, discs) to an indexed Mesh with
// unit normals and uvs, and small helpers that add materials, meshes, instances and views to a
// Scene. Every scene in this folder builds its geometry through these, so the meshes share one
// convention: counter-clockwise triangles seen from outside, normals always present.
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "deepimage/Scene.h"

namespace deepimage::procedural {

// Two unit vectors completing the unit vector n to a right-handed orthonormal basis
// (Duff et al. 2017, branchless and continuous away from n.z = -1).
void orthonormalBasis(const glm::vec3& n, glm::vec3& tangent, glm::vec3& bitangent);

class MeshBuilder {
 public:
  MeshBuilder(std::string name, uint32_t material);

  void reserve(size_t vertices, size_t triangles);
  size_t vertexCount() const { return mMesh.positions.size(); }
  size_t triangleCount() const { return mMesh.indices.size() / 3; }

  uint32_t addVertex(const glm::vec3& position, const glm::vec3& normal,
                     const glm::vec2& uv = glm::vec2(0.0f));
  void addTriangle(uint32_t a, uint32_t b, uint32_t c);
  // a, b, c, d counter-clockwise; split along a-c.
  void addQuadIndices(uint32_t a, uint32_t b, uint32_t c, uint32_t d);

  // The parallelogram corner + s * edgeU + t * edgeV, s and t in [0, 1], tessellated into
  // cellsU x cellsV cells that share their vertices and edges; uv runs over [0, uvScale].
  void addGrid(const glm::vec3& corner, const glm::vec3& edgeU, const glm::vec3& edgeV,
               int cellsU = 1, int cellsV = 1, glm::vec2 uvScale = glm::vec2(1.0f));
  void addQuad(const glm::vec3& corner, const glm::vec3& edgeU, const glm::vec3& edgeV,
               glm::vec2 uvScale = glm::vec2(1.0f)) {
    addGrid(corner, edgeU, edgeV, 1, 1, uvScale);
  }

  // A parallelepiped: centre +- halfX +- halfY +- halfZ, flat-shaded (24 vertices).
  void addBox(const glm::vec3& centre, const glm::vec3& halfX, const glm::vec3& halfY,
              const glm::vec3& halfZ);
  void addBox(const glm::vec3& lo, const glm::vec3& hi);
  // A beam of rectangular section (width across, height along `up` projected) from a to b.
  void addBeam(const glm::vec3& a, const glm::vec3& b, float width, float height,
               const glm::vec3& up = glm::vec3(0.0f, 1.0f, 0.0f));

  // A truncated cone (a cylinder when radiusA == radiusB) from a to b, smooth-shaded sides.
  void addFrustum(const glm::vec3& a, const glm::vec3& b, float radiusA, float radiusB, int sides,
                  bool caps);
  void addCylinder(const glm::vec3& a, const glm::vec3& b, float radius, int sides, bool caps) {
    addFrustum(a, b, radius, radius, sides, caps);
  }

  // A circular section swept along a polyline with parallel-transported frames (no twist).
  // Corners should be pre-rounded (see roundCorners) for bends that keep their radius.
  void addTube(std::span<const glm::vec3> path, float radius, int sides, bool caps);

  // A torus around `axis` through `centre`.
  void addTorus(const glm::vec3& centre, const glm::vec3& axis, float majorRadius,
                float minorRadius, int majorSegments, int minorSegments);

  // An ellipsoidal cap: the part of the ellipsoid (radius across, `height` along axis) within
  // polar angle maxPolar of axis. maxPolar = pi/2 gives a dome (tank head), pi a whole ellipsoid.
  void addEllipsoidCap(const glm::vec3& centre, const glm::vec3& axis, float radius, float height,
                       float maxPolar, int segments, int rings);
  void addSphere(const glm::vec3& centre, float radius, int segments, int rings);

  // A flat ring (a disc when innerRadius is 0) facing `normal`: a single sheet.
  void addAnnulus(const glm::vec3& centre, const glm::vec3& normal, float innerRadius,
                  float outerRadius, int segments);

  // Appends another mesh, transformed (normals by the inverse transpose).
  void append(const Mesh& other, const glm::mat4& transform);

  const Mesh& mesh() const { return mMesh; }
  Mesh& mesh() { return mMesh; }  // for per-vertex touches after a primitive, e.g. uvs
  Mesh build() && { return std::move(mMesh); }

 private:
  Mesh mMesh;
};

// Replaces each interior corner of a polyline by a circular arc of the given radius (clamped to
// half of each adjoining segment), sampled with about one point per arcStepRadians: pipe bends.
std::vector<glm::vec3> roundCorners(std::span<const glm::vec3> points, float radius,
                                    float arcStepRadians = 0.3f);

// Scene helpers.
uint32_t addMaterial(Scene& scene, std::string name, const glm::vec3& colour, float opacity,
                     int32_t texture = -1);
uint32_t addMesh(Scene& scene, Mesh mesh);  // returns its index; adds no instance
void addInstance(Scene& scene, uint32_t mesh, const glm::mat4& transform = glm::mat4(1.0f),
                 std::optional<uint32_t> material = std::nullopt);
// addMesh plus one identity instance.
uint32_t addMeshInstance(Scene& scene, Mesh mesh);

View perspectiveView(std::string name, const glm::vec3& eye, const glm::vec3& target,
                     float fovYDegrees, float nearPlane, float farPlane,
                     const glm::vec3& up = glm::vec3(0.0f, 1.0f, 0.0f));
View orthographicView(std::string name, const glm::vec3& eye, const glm::vec3& target, float height,
                      float nearPlane, float farPlane,
                      const glm::vec3& up = glm::vec3(0.0f, 1.0f, 0.0f));
// Sets near and far to the eye-space depth range of the box's corners, widened by a small
// margin; near is kept at least minNear (cameras inside the box keep minNear).
void fitDepthRange(Camera& camera, const std::pair<glm::vec3, glm::vec3>& bounds, float minNear);

// A light from above and to the side and a dark grey opaque background, shared by all scenes.
void setStandardLook(Scene& scene);

// Distinct, saturated colours for index i (hues spaced by the golden angle).
glm::vec3 paletteColour(int index, float saturation = 0.6f, float value = 0.9f);

}  // namespace deepimage::procedural
