#pragma once
// The scene: plain data that every backend reads. Meshes are indexed triangle lists in object
// space; instances place them in the world and may override their material.
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "deepimage/Camera.h"
#include "deepimage/Texture.h"

namespace deepimage {

struct Material {
  std::string name;
  glm::vec4 baseColor{1.0f};    // sRGB-encoded RGB (decoded to shade), alpha x opacity
  float opacity = 1.0f;         // the scene's transparency; fragments carry baseColor.a * opacity
  int32_t diffuseTexture = -1;  // index into Scene::textures, or -1
  // HDR light (>= 1): depth of field and its reference see the shaded colour times this, in
  // linear light (lamps); fragments, the OIT path and PNGs keep it at 1 (docs/DOF.md).
  float emission = 1.0f;
};

struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // empty: flat normals from the triangle
  std::vector<glm::vec2> uvs;      // empty: (0, 0)
  std::vector<uint32_t> indices;   // three per triangle
  uint32_t material = 0;           // index into Scene::materials

  size_t triangleCount() const { return indices.size() / 3; }
};

struct Instance {
  uint32_t mesh = 0;
  glm::mat4 transform{1.0f};
  std::optional<uint32_t> material;  // overrides the mesh's material
};

struct Light {
  glm::vec3 direction{-0.3f, -1.0f, -0.5f};  // world space, towards which the light travels
  glm::vec3 color{0.8f};
  glm::vec3 ambient{0.3f};
};

struct Scene {
  std::string name;
  std::vector<Mesh> meshes;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Instance> instances;
  std::vector<View> views;  // the first is the default
  Light light;
  glm::vec4 background{0.0f, 0.0f, 0.0f, 1.0f};  // linear, premultiplied: what resolves go over
  int defaultWidth = 1920;
  int defaultHeight = 1080;

  size_t triangleCount() const;  // over instances
  const View* findView(const std::string& name) const;
  // World-space bounds over instances: {min, max}. Empty scene: {0, 0}.
  std::pair<glm::vec3, glm::vec3> bounds() const;
  // A perspective view framing the bounds, looking down -z of the world at a slight angle.
  View framingView(const std::string& name = "default") const;
};

}  // namespace deepimage
