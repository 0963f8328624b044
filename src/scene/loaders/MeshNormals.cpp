#include "scene/loaders/MeshNormals.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <numbers>
#include <unordered_map>
#include <vector>

namespace deepimage::detail {

namespace {

// A position's bits (with -0 as +0), so equal positions group however they are numbered.
struct PositionKey {
  uint32_t bits[3];
  bool operator==(const PositionKey&) const = default;
};
struct PositionHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
    return size_t(h);
  }
};
PositionKey keyOf(glm::vec3 p) {
  return {std::bit_cast<uint32_t>(p.x + 0.0f), std::bit_cast<uint32_t>(p.y + 0.0f),
          std::bit_cast<uint32_t>(p.z + 0.0f)};
}

// A vertex copy for a corner whose normal differs from the vertex's first one.
struct SplitKey {
  uint32_t vertex;
  uint32_t bits[3];
  bool operator==(const SplitKey&) const = default;
};
struct SplitHash {
  size_t operator()(const SplitKey& k) const {
    uint64_t h = 1469598103934665603ull ^ k.vertex;
    for (uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
    return size_t(h);
  }
};

// A vertex's attributes as bits: position, normal, uv (8 words; absent ones stay 0).
struct VertexKey {
  std::array<uint32_t, 8> bits{};
  bool operator==(const VertexKey&) const = default;
};
struct VertexHash {
  size_t operator()(const VertexKey& k) const {
    uint64_t h = 1469598103934665603ull;
    for (uint32_t b : k.bits) h = (h ^ b) * 1099511628211ull;
    return size_t(h);
  }
};

bool lexLess(const glm::dvec3& a, const glm::dvec3& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.y != b.y) return a.y < b.y;
  return a.z < b.z;
}

// Sums in ascending order of value: the same set of contributions always adds the same way.
glm::dvec3 orderedSum(std::vector<glm::dvec3>& terms) {
  std::sort(terms.begin(), terms.end(), lexLess);
  glm::dvec3 sum(0.0);
  for (const glm::dvec3& t : terms) sum += t;
  return sum;
}

}  // namespace

void weldIdenticalVertices(Mesh& mesh) {
  const bool normals = mesh.normals.size() == mesh.positions.size();
  const bool uvs = mesh.uvs.size() == mesh.positions.size();
  std::unordered_map<VertexKey, uint32_t, VertexHash> index;
  index.reserve(mesh.positions.size());
  Mesh out;
  for (uint32_t& i : mesh.indices) {
    VertexKey key;
    for (int c = 0; c < 3; ++c) key.bits[size_t(c)] = std::bit_cast<uint32_t>(mesh.positions[i][c]);
    if (normals)
      for (int c = 0; c < 3; ++c)
        key.bits[size_t(3 + c)] = std::bit_cast<uint32_t>(mesh.normals[i][c]);
    if (uvs)
      for (int c = 0; c < 2; ++c) key.bits[size_t(6 + c)] = std::bit_cast<uint32_t>(mesh.uvs[i][c]);
    auto [it, added] = index.emplace(key, uint32_t(out.positions.size()));
    if (added) {
      out.positions.push_back(mesh.positions[i]);
      if (normals) out.normals.push_back(mesh.normals[i]);
      if (uvs) out.uvs.push_back(mesh.uvs[i]);
    }
    i = it->second;
  }
  mesh.positions = std::move(out.positions);
  mesh.normals = std::move(out.normals);
  mesh.uvs = std::move(out.uvs);
}

void generateNormals(Mesh& mesh, double creaseDegrees) {
  const size_t vertices = mesh.positions.size();
  const size_t faces = mesh.indices.size() / 3;
  // Each face's unit normal and its corners' angles, in double from its own corners only.
  std::vector<glm::dvec3> faceNormal(faces);
  std::vector<std::array<double, 3>> cornerAngle(faces);
  for (size_t f = 0; f < faces; ++f) {
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k) p[k] = glm::dvec3(mesh.positions[mesh.indices[3 * f + k]]);
    const glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
    const double len = glm::length(n);
    faceNormal[f] = len > 0.0 && std::isfinite(len) ? n / len : glm::dvec3(0.0);
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      cornerAngle[f][k] = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
    }
  }

  // Corners grouped by position (a counting sort into one array).
  std::unordered_map<PositionKey, uint32_t, PositionHash> groupOf;
  groupOf.reserve(vertices);
  std::vector<uint32_t> vertexGroup(vertices);
  for (size_t v = 0; v < vertices; ++v)
    vertexGroup[v] =
        groupOf.emplace(keyOf(mesh.positions[v]), uint32_t(groupOf.size())).first->second;
  std::vector<uint32_t> start(groupOf.size() + 1, 0);
  for (uint32_t i : mesh.indices) ++start[vertexGroup[i] + 1];
  for (size_t g = 0; g < groupOf.size(); ++g) start[g + 1] += start[g];
  std::vector<uint32_t> corners(mesh.indices.size());
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t c = 0; c < mesh.indices.size(); ++c)
      corners[fill[vertexGroup[mesh.indices[c]]]++] = uint32_t(c);
  }

  const double cosCrease = std::cos(creaseDegrees * std::numbers::pi / 180.0);
  std::vector<glm::vec3> cornerNormal(mesh.indices.size());
  std::vector<glm::dvec3> terms;
  auto contribution = [&](uint32_t c) { return faceNormal[c / 3] * cornerAngle[c / 3][c % 3]; };
  auto finish = [&](glm::dvec3 sum, uint32_t c) {
    double len = glm::length(sum);
    if (!(len > 0.0) || !std::isfinite(len)) {
      sum = faceNormal[c / 3];  // nothing usable around it: its own face, or +z
      len = glm::length(sum);
      if (!(len > 0.0)) return glm::vec3(0.0f, 0.0f, 1.0f);
    }
    return glm::vec3(sum / len);
  };
  for (size_t g = 0; g < groupOf.size(); ++g) {
    const uint32_t* begin = corners.data() + start[g];
    const uint32_t* end = corners.data() + start[g + 1];
    // A hub of very many faces is smoothed as one (crease tests there would be quadratic).
    if (end - begin > 1024) {
      terms.clear();
      for (const uint32_t* d = begin; d != end; ++d) terms.push_back(contribution(*d));
      const glm::dvec3 sum = orderedSum(terms);
      for (const uint32_t* c = begin; c != end; ++c) cornerNormal[*c] = finish(sum, *c);
      continue;
    }
    for (const uint32_t* c = begin; c != end; ++c) {
      const glm::dvec3& own = faceNormal[*c / 3];
      terms.clear();
      for (const uint32_t* d = begin; d != end; ++d)
        if (glm::dot(own, faceNormal[*d / 3]) >= cosCrease) terms.push_back(contribution(*d));
      cornerNormal[*c] = finish(orderedSum(terms), *c);
    }
  }

  // One normal per vertex: a vertex whose corners disagree is copied for each other normal.
  mesh.normals.assign(vertices, glm::vec3(0.0f));
  std::vector<bool> set(vertices, false);
  std::unordered_map<SplitKey, uint32_t, SplitHash> copies;
  for (size_t c = 0; c < mesh.indices.size(); ++c) {
    const uint32_t v = mesh.indices[c];
    const glm::vec3 n = cornerNormal[c];
    if (!set[v]) {
      set[v] = true;
      mesh.normals[v] = n;
      continue;
    }
    if (std::memcmp(&mesh.normals[v], &n, sizeof n) == 0) continue;
    const SplitKey key{
        v,
        {std::bit_cast<uint32_t>(n.x), std::bit_cast<uint32_t>(n.y), std::bit_cast<uint32_t>(n.z)}};
    auto [it, added] = copies.emplace(key, uint32_t(mesh.positions.size()));
    if (added) {
      mesh.positions.push_back(mesh.positions[v]);
      mesh.normals.push_back(n);
      if (!mesh.uvs.empty()) mesh.uvs.push_back(mesh.uvs[v]);
    }
    mesh.indices[c] = it->second;
  }
}

}  // namespace deepimage::detail
