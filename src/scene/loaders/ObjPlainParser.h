#pragma once
// A fast reader for the plain subset of OBJ/MTL that real scenes mostly use (v, vt, vn,
// triangles, o, usemtl, one mtllib; newmtl, Kd, d, map_Kd), giving exactly what assimp's OBJ
// importer gives for such a file: the same materials in the same order (assimp's
// "DefaultMaterial" first), the same meshes (one per object, split where usemtl changes the
// material of a mesh that has faces), the same floats (assimp's own fast_atof), the face
// corners in file order. Anything outside the subset declines (nullopt), and the caller loads
// the file through assimp as before; the file has passed checkObjFile first.
#include <cstdint>
#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace deepimage::detail {

struct PlainObjMaterial {
  std::string name;
  glm::vec3 diffuse{0.6f};  // assimp's default for a material without Kd
  float opacity = 1.0f;
  std::string diffuseTexture;  // as written after map_Kd; empty: none
};

// One mesh, its triangles' corners in file order (three per triangle, not yet welded).
struct PlainObjMesh {
  std::string name;
  uint32_t material = 0;  // index into PlainObj::materials
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // empty where the faces give none
  std::vector<glm::vec2> uvs;      // empty where the faces give none
};

struct PlainObj {
  std::vector<PlainObjMaterial> materials;
  std::vector<PlainObjMesh> meshes;  // those with faces, as assimp lists them
};

// `bytes` is the whole OBJ file at `path`, already checked by checkObjFile.
std::optional<PlainObj> readPlainObj(const std::filesystem::path& path, std::string_view bytes);

}  // namespace deepimage::detail
