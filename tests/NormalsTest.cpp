// Generated normals do not depend on the order of the faces: the Stanford bunny (no normals in
// its OBJ) and a small mesh are written by the test as OBJ, PLY and glTF with their faces in
// file order, reversed and shuffled, and every loader must give each triangle corner the same
// normal bits. Also: a crease keeps a cube flat, and a sphere shades smooth.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "deepimage/DataPaths.h"
#include "deepimage/SceneLoader.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

struct Triangles {
  std::vector<glm::vec3> positions;
  std::vector<uint32_t> indices;
};

fs::path tempDir() {
  const fs::path dir =
      fs::temp_directory_path() /
      ("deepimage-normals-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir;
}

std::string base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t n = uint8_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= uint8_t(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) n |= uint8_t(bytes[i + 2]);
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=');
    out.push_back(i + 2 < bytes.size() ? kAlphabet[n & 63] : '=');
  }
  return out;
}

// Positions printed with 9 significant digits read back as the same floats.
void writeObj(const fs::path& path, const Triangles& t) {
  std::ofstream out(path);
  out.precision(9);
  for (const glm::vec3& p : t.positions) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
  for (size_t i = 0; i < t.indices.size(); i += 3)
    out << "f " << t.indices[i] + 1 << ' ' << t.indices[i + 1] + 1 << ' ' << t.indices[i + 2] + 1
        << '\n';
}

void writePly(const fs::path& path, const Triangles& t) {
  std::ofstream out(path);
  out.precision(9);
  out << "ply\nformat ascii 1.0\nelement vertex " << t.positions.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
      << t.indices.size() / 3 << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const glm::vec3& p : t.positions) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
  for (size_t i = 0; i < t.indices.size(); i += 3)
    out << "3 " << t.indices[i] << ' ' << t.indices[i + 1] << ' ' << t.indices[i + 2] << '\n';
}

void writeGltf(const fs::path& path, const Triangles& t) {
  std::string bin(t.positions.size() * 12 + t.indices.size() * 4, '\0');
  std::memcpy(bin.data(), t.positions.data(), t.positions.size() * 12);
  std::memcpy(bin.data() + t.positions.size() * 12, t.indices.data(), t.indices.size() * 4);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : t.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const size_t vb = t.positions.size() * 12, ib = t.indices.size() * 4;
  std::ofstream out(path);
  out.precision(9);
  out << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
      << R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)"
      << R"("buffers":[{"byteLength":)" << bin.size()
      << R"(,"uri":"data:application/octet-stream;base64,)" << base64(bin) << R"("}],)"
      << R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":)" << vb
      << R"(,"target":34962},{"buffer":0,"byteOffset":)" << vb << R"(,"byteLength":)" << ib
      << R"(,"target":34963}],"accessors":[{"bufferView":0,"componentType":5126,"count":)"
      << t.positions.size() << R"(,"type":"VEC3","min":[)" << lo.x << ',' << lo.y << ',' << lo.z
      << "],\"max\":[" << hi.x << ',' << hi.y << ',' << hi.z
      << R"(]},{"bufferView":1,"componentType":5125,"count":)" << t.indices.size()
      << R"(,"type":"SCALAR"}]})";
}

// Every triangle corner of a loaded scene, keyed by its triangle's three positions (rotated to
// start at the smallest) and the corner: position bits and normal bits, whatever the order of
// faces and vertices in the file.
using CornerKey = std::array<uint32_t, 9>;
std::map<std::pair<CornerKey, int>, std::array<uint32_t, 3>> cornerNormals(const Scene& scene) {
  std::map<std::pair<CornerKey, int>, std::array<uint32_t, 3>> out;
  for (const Mesh& m : scene.meshes) {
    EXPECT_EQ(m.normals.size(), m.positions.size());
    for (size_t i = 0; i + 2 < m.indices.size(); i += 3) {
      std::array<std::array<uint32_t, 3>, 3> p;
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c)
          p[k][c] = std::bit_cast<uint32_t>(m.positions[m.indices[i + k]][c]);
      const int first = int(std::min_element(p.begin(), p.end()) - p.begin());
      CornerKey key;
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) key[3 * k + c] = p[(first + k) % 3][c];
      for (int k = 0; k < 3; ++k) {
        const glm::vec3 n = m.normals[m.indices[i + (first + k) % 3]];
        out[{key, k}] = {std::bit_cast<uint32_t>(n.x), std::bit_cast<uint32_t>(n.y),
                         std::bit_cast<uint32_t>(n.z)};
      }
    }
  }
  return out;
}

Triangles flatten(const Scene& scene) {
  Triangles t;
  for (const Mesh& m : scene.meshes) {
    const uint32_t base = uint32_t(t.positions.size());
    t.positions.insert(t.positions.end(), m.positions.begin(), m.positions.end());
    for (uint32_t i : m.indices) t.indices.push_back(base + i);
  }
  return t;
}

// The faces reversed, or shuffled (and the vertices renumbered in a shuffled order too).
Triangles reorder(const Triangles& t, bool shuffle) {
  const size_t faces = t.indices.size() / 3;
  std::vector<size_t> order(faces);
  for (size_t f = 0; f < faces; ++f) order[f] = faces - 1 - f;
  std::vector<uint32_t> renumber(t.positions.size());
  for (size_t v = 0; v < renumber.size(); ++v) renumber[v] = uint32_t(v);
  if (shuffle) {
    std::mt19937 rng(16);
    std::shuffle(order.begin(), order.end(), rng);
    std::shuffle(renumber.begin(), renumber.end(), rng);
  }
  Triangles out;
  out.positions.resize(t.positions.size());
  for (size_t v = 0; v < renumber.size(); ++v) out.positions[renumber[v]] = t.positions[v];
  for (size_t f : order)
    for (int k = 0; k < 3; ++k) out.indices.push_back(renumber[t.indices[3 * f + k]]);
  return out;
}

// Writes t in each order with `write`, loads each and expects the same corner normals.
template <typename Write>
void expectOrderIndependent(const Triangles& t, const std::string& ext, Write write) {
  const fs::path dir = tempDir();
  const fs::path a = dir / ("given" + ext), b = dir / ("reversed" + ext),
                 c = dir / ("shuffled" + ext);
  write(a, t);
  write(b, reorder(t, false));
  write(c, reorder(t, true));
  const auto given = cornerNormals(loadMeshFile(a));
  ASSERT_EQ(given.size(), t.indices.size()) << ext;
  EXPECT_TRUE(given == cornerNormals(loadMeshFile(b))) << ext << ": reversed faces";
  EXPECT_TRUE(given == cornerNormals(loadMeshFile(c))) << ext << ": shuffled faces";
  fs::remove_all(dir);
}

// A UV sphere's triangles (poles included), shared vertices.
Triangles sphere(int rings, int segments) {
  Triangles t;
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const float theta = float(M_PI) * float(r) / float(rings);
      const float phi = 2.0f * float(M_PI) * float(s) / float(segments);
      t.positions.emplace_back(std::sin(theta) * std::cos(phi), std::cos(theta),
                               std::sin(theta) * std::sin(phi));
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const uint32_t a = uint32_t(r * segments + s),
                     b = uint32_t(r * segments + (s + 1) % segments);
      const uint32_t c = a + uint32_t(segments), d = b + uint32_t(segments);
      t.indices.insert(t.indices.end(), {a, c, b, b, c, d});
    }
  return t;
}

Triangles bunnyOrSkip() {
  const DataPaths data = DataPaths::fromEnvironment();
  if (!data.has("stanford-bunny/bunny.obj")) return {};
  return flatten(loadMeshFile(data.require("stanford-bunny/bunny.obj")));
}

TEST(NormalsTest, BunnyFaceOrderDoesNotChangeNormalsObj) {
  const Triangles bunny = bunnyOrSkip();
  if (bunny.indices.empty()) GTEST_SKIP() << "stanford-bunny/bunny.obj not in the data directory";
  expectOrderIndependent(bunny, ".obj", writeObj);
}

TEST(NormalsTest, BunnyFaceOrderDoesNotChangeNormalsPly) {
  const Triangles bunny = bunnyOrSkip();
  if (bunny.indices.empty()) GTEST_SKIP() << "stanford-bunny/bunny.obj not in the data directory";
  expectOrderIndependent(bunny, ".ply", writePly);
}

TEST(NormalsTest, BunnyFaceOrderDoesNotChangeNormalsGltf) {
  const Triangles bunny = bunnyOrSkip();
  if (bunny.indices.empty()) GTEST_SKIP() << "stanford-bunny/bunny.obj not in the data directory";
  expectOrderIndependent(bunny, ".gltf", writeGltf);
}

// Without the data set: a sphere with a seam of duplicated positions, on every loader.
TEST(NormalsTest, SphereFaceOrderDoesNotChangeNormalsOnEveryLoader) {
  Triangles t = sphere(12, 16);
  // Duplicate one meridian's vertices (as a uv seam does) for the faces on one side of it.
  const uint32_t n = uint32_t(t.positions.size());
  for (uint32_t r = 0; r <= 12; ++r) t.positions.push_back(t.positions[r * 16]);
  for (size_t i = 0; i < t.indices.size() / 2; ++i)
    if (t.indices[i] % 16 == 0) t.indices[i] = n + t.indices[i] / 16;
  expectOrderIndependent(t, ".obj", writeObj);
  expectOrderIndependent(t, ".ply", writePly);
  expectOrderIndependent(t, ".gltf", writeGltf);
}

TEST(NormalsTest, SphereShadesSmoothAcrossItsSeam) {
  Triangles t = sphere(24, 32);
  const fs::path dir = tempDir();
  writePly(dir / "sphere.ply", t);
  const Scene s = loadMeshFile(dir / "sphere.ply");
  fs::remove_all(dir);
  ASSERT_EQ(s.meshes.size(), 1u);
  const Mesh& m = s.meshes[0];
  // Away from the poles (whose fans are uneven) the normal is along the radius (inward: the
  // faces wind that way) within a degree.
  for (size_t v = 0; v < m.positions.size(); ++v) {
    if (std::abs(m.positions[v].y) > 0.95f) continue;
    EXPECT_GT(std::abs(glm::dot(m.normals[v], glm::normalize(m.positions[v]))), 0.9998f) << v;
  }
}

TEST(NormalsTest, CubeKeepsItsCreases) {
  Triangles t;
  for (int i = 0; i < 8; ++i) t.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  t.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4,
               2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  const fs::path dir = tempDir();
  writeObj(dir / "cube.obj", t);
  const Scene s = loadMeshFile(dir / "cube.obj");
  fs::remove_all(dir);
  for (const Mesh& m : s.meshes)
    for (size_t i = 0; i < m.indices.size(); i += 3) {
      const glm::vec3 p0 = m.positions[m.indices[i]], p1 = m.positions[m.indices[i + 1]],
                      p2 = m.positions[m.indices[i + 2]];
      const glm::vec3 face = glm::normalize(glm::cross(p1 - p0, p2 - p0));
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m.normals[m.indices[i + k]], face);
    }
}

}  // namespace
}  // namespace deepimage
