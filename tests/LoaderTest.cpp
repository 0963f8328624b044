// Loaders: small valid OBJ/MTL, PLY (ASCII and binary), glTF/GLB and JSON scene files written
// into a temporary folder and read back; then truncated and malformed versions of each, which
// must fail with a FileError naming the file. Also DataPaths and the real meshes when present.
#include <gtest/gtest.h>
#include <stb/stb_image_write.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "ScopedEnv.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/SceneLoader.h"
#include "deepimage/Srgb.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

// ---- helpers ----

std::string base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t n =
        (uint8_t(bytes[i]) << 16) | (uint8_t(bytes[i + 1]) << 8) | uint8_t(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kAlphabet[(n >> (6 * k)) & 63]);
  }
  if (i < bytes.size()) {
    uint32_t n = uint8_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= uint8_t(bytes[i + 1]) << 8;
    out.push_back(kAlphabet[(n >> 18) & 63]);
    out.push_back(kAlphabet[(n >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

template <typename T>
void append(std::string& out, T value) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  out.append(b, sizeof(T));
}

void expectVec(const glm::vec3& a, const glm::vec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-5f);
  EXPECT_NEAR(a.y, b.y, 1e-5f);
  EXPECT_NEAR(a.z, b.z, 1e-5f);
}

using test::ScopedEnv;

class LoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    mDir = fs::temp_directory_path() /
           ("deepimage-loader-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(mDir);
    fs::create_directories(mDir);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(mDir, ec);
  }

  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path p = mDir / name;
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out << bytes;
    return p;
  }

  static std::string read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  // A 2x2 RGBA PNG: red, green / blue, white with alpha 128.
  fs::path writePng(const std::string& name) const {
    const uint8_t rgba[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 128};
    const fs::path p = mDir / name;
    fs::create_directories(p.parent_path());
    EXPECT_NE(stbi_write_png(p.string().c_str(), 2, 2, 4, rgba, 8), 0);
    return p;
  }

  // Expects loading to fail with a FileError whose message names `path` and contains `needle`.
  template <typename Load>
  void expectFileError(Load load, const fs::path& path, const std::string& needle) const {
    try {
      load();
      ADD_FAILURE() << "no error for " << path << " (expected '" << needle << "')";
    } catch (const FileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path.string()), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not a FileError: " << e.what();
    }
  }

  void expectMeshError(const fs::path& path, const std::string& needle) const {
    expectFileError([&] { loadMeshFile(path); }, path, needle);
  }

  void expectSceneError(const fs::path& path, const std::string& needle) const {
    expectFileError([&] { loadJsonScene(path, mData); }, path, needle);
  }

  fs::path mDir;
  DataPaths mData{fs::path(), fs::path()};
};

// ---- OBJ ----

constexpr const char* kQuadObj =
    "# a unit quad in two halves, one per material\n"
    "mtllib quad.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "vn 0 0 1\n"
    "o red\nusemtl red\nf 1/1/1 2/2/1 3/3/1\n"
    "o textured\nusemtl textured\nf 1/1/1 3/3/1 4/4/1\n"
    "o again\nusemtl again\nf -4/-4/-1 -3/-3/-1 -2/-2/-1 -1/-1/-1\n";

constexpr const char* kQuadMtl =
    "newmtl red\nKd 1 0 0\nd 0.25\n"
    "newmtl textured\nKd 0.5 0.5 0.5\nmap_Kd textures\\checker.png\n"
    "newmtl again\nKd 0 0 0\nmap_Kd textures/checker.png\n";

TEST_F(LoaderTest, ObjWithMaterialsAndSharedTexture) {
  writePng("textures/checker.png");
  write("quad.mtl", kQuadMtl);
  const fs::path obj = write("quad.obj", kQuadObj);
  const Scene scene = loadMeshFile(obj);

  EXPECT_EQ(scene.name, "quad");
  EXPECT_EQ(scene.triangleCount(), 4u);  // two triangles and a quad split in two
  ASSERT_EQ(scene.meshes.size(), 3u);
  ASSERT_EQ(scene.instances.size(), 3u);
  ASSERT_FALSE(scene.views.empty());
  for (const Instance& inst : scene.instances) EXPECT_EQ(inst.transform, glm::mat4(1.0f));

  std::map<std::string, const Material*> byName;
  for (const Material& m : scene.materials) byName[m.name] = &m;
  ASSERT_TRUE(byName.count("red") && byName.count("textured") && byName.count("again"));
  EXPECT_EQ(byName["red"]->baseColor, glm::vec4(1, 0, 0, 1));
  EXPECT_FLOAT_EQ(byName["red"]->opacity, 0.25f);
  EXPECT_EQ(byName["red"]->diffuseTexture, -1);
  EXPECT_FLOAT_EQ(byName["textured"]->opacity, 1.0f);
  EXPECT_NEAR(byName["textured"]->baseColor.r, 0.5f, 1e-6f);
  // Both materials name the same file (once with a Windows separator): decoded once.
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(byName["textured"]->diffuseTexture, 0);
  EXPECT_EQ(byName["again"]->diffuseTexture, 0);
  // Kd 0 0 0 beside map_Kd means "the texture alone".
  EXPECT_EQ(byName["again"]->baseColor, glm::vec4(1.0f));
  EXPECT_EQ(scene.textures[0].width(), 2);
  EXPECT_TRUE(scene.textures[0].hasAlpha());

  // The red triangle: positions and uvs as written, normals +z.
  const Mesh* redMesh = nullptr;
  for (const Mesh& m : scene.meshes)
    if (scene.materials[m.material].name == "red") redMesh = &m;
  ASSERT_NE(redMesh, nullptr);
  ASSERT_EQ(redMesh->indices.size(), 3u);
  ASSERT_EQ(redMesh->uvs.size(), redMesh->positions.size());
  ASSERT_EQ(redMesh->normals.size(), redMesh->positions.size());
  const glm::vec3 expectedPos[] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  const glm::vec2 expectedUv[] = {{0, 0}, {1, 0}, {1, 1}};
  for (int k = 0; k < 3; ++k) {
    const uint32_t i = redMesh->indices[k];
    expectVec(redMesh->positions[i], expectedPos[k]);
    EXPECT_NEAR(redMesh->uvs[i].x, expectedUv[k].x, 1e-6f);
    EXPECT_NEAR(redMesh->uvs[i].y, expectedUv[k].y, 1e-6f);
    expectVec(redMesh->normals[i], {0, 0, 1});
  }
  // Identical corners are shared, not duplicated per face.
  size_t vertices = 0;
  for (const Mesh& m : scene.meshes) vertices += m.positions.size();
  EXPECT_EQ(vertices, 3u + 3u + 4u);
}

TEST_F(LoaderTest, ObjMissingTextureAndLibraryOnlyWarn) {
  write("a.mtl", "newmtl m\nKd 0.2 0.4 0.6\nmap_Kd nowhere.png\n");
  const fs::path obj = write("a.obj",
                             "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\n"
                             "f 1 2 3\n");
  testing::internal::CaptureStderr();
  const Scene scene = loadMeshFile(obj);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("nowhere.png"), std::string::npos) << err;
  EXPECT_EQ(scene.triangleCount(), 1u);
  EXPECT_TRUE(scene.textures.empty());
  bool found = false;
  for (const Material& m : scene.materials) {
    if (m.name != "m") continue;
    found = true;
    EXPECT_EQ(m.diffuseTexture, -1);
    EXPECT_NEAR(m.baseColor.b, 0.6f, 1e-6f);
  }
  EXPECT_TRUE(found);

  const fs::path noLib = write("b.obj", "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  testing::internal::CaptureStderr();
  EXPECT_EQ(loadMeshFile(noLib).triangleCount(), 1u);
  EXPECT_NE(testing::internal::GetCapturedStderr().find("gone.mtl"), std::string::npos);
}

TEST_F(LoaderTest, ObjGeneratesNormalsWhenMissing) {
  const fs::path obj = write("n.obj", "v 0 0 0\nv 1 0 0\nv 0 0 -1\nf 1 2 3\n");
  const Scene scene = loadMeshFile(obj);
  ASSERT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.meshes[0].normals.size(), 3u);
  expectVec(scene.meshes[0].normals[0], {0, 1, 0});
  EXPECT_TRUE(scene.meshes[0].uvs.empty());
}

TEST_F(LoaderTest, MalformedObjIsRejectedWithItsLine) {
  const std::string head = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  const std::map<std::string, std::pair<std::string, std::string>> cases = {
      {"cut-face", {head + "f 1 2 3\nf 1 2", "line 6: face with 2 vertices"}},
      {"cut-vertex", {head + "f 1 2 3\nv 1.0 2.", "line 6: vertex with 2 numbers"}},
      {"cut-ref", {head + "f 1 2 3/", "line 5: malformed face vertex '3/'"}},
      {"cut-keyword", {head + "f 1 2 3\nusem", "line 6: unknown statement 'usem'"}},
      {"range", {head + "f 1 2 9\n", "line 5: vertex index 9 out of range"}},
      {"negative", {head + "f -1 -2 -5\n", "line 5: vertex index -5"}},
      {"zero", {head + "f 0 1 2\n", "vertex index 0"}},
      {"uv-range", {head + "vt 0 0\nf 1/1 2/2 3/1\n", "texture coordinate index 2"}},
      {"nan", {"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "line 2: vertex: 'nan'"}},
      {"inf", {"v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", "not a finite number"}},
      {"word", {"v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n", "'x' is not a number"}},
      {"normal", {head + "vn 0 1\nf 1 2 3\n", "normal with 2 numbers"}},
      {"line", {head + "l 1 2\n", "line element"}},
      {"point", {head + "p 1\n", "point element"}},
      {"no-faces", {head, "no faces"}},
      {"text", {"this is not an obj file\n", "unknown statement 'this'"}},
      {"binary", {std::string("v 0 0 0\n\0\1\2", 11), "binary data"}},
      {"empty", {"", "empty file"}},
  };
  for (const auto& [name, c] : cases) {
    SCOPED_TRACE(name);
    expectMeshError(write(name + ".obj", c.first), c.second);
  }
}

TEST_F(LoaderTest, EveryPrefixOfAnObjEitherLoadsOrFailsCleanly) {
  write("quad.mtl", kQuadMtl);
  writePng("textures/checker.png");
  const std::string text = kQuadObj;
  for (size_t n = 0; n < text.size(); n += 3) {
    const fs::path p = write("cut.obj", text.substr(0, n));
    try {
      const Scene s = loadMeshFile(p);
      EXPECT_GT(s.triangleCount(), 0u);
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos);
    }
  }
}

// ---- PLY ----

std::string plyHeader(const std::string& format, int vertices, int faces,
                      const std::string& extraVertexProps = "") {
  return "ply\nformat " + format + " 1.0\ncomment test\nelement vertex " +
         std::to_string(vertices) + "\nproperty float x\nproperty float y\nproperty float z\n" +
         extraVertexProps + "element face " + std::to_string(faces) +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

const std::vector<glm::vec3> kQuadPositions = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};

std::string asciiPly() {
  std::string s = plyHeader("ascii", 4, 2, "property float s\nproperty float t\n");
  s += "0 0 0 0 0\n2 0 0 1 0\n2 1 0 1 1\n0 1 0 0 1\n";
  s += "3 0 1 2\n3 0 2 3\n";
  return s;
}

std::string binaryPly(bool bigEndian, int declaredVertices = 4,
                      const std::vector<std::vector<int>>& faces = {{0, 1, 2}, {0, 2, 3}}) {
  std::string s = plyHeader(bigEndian ? "binary_big_endian" : "binary_little_endian",
                            declaredVertices, static_cast<int>(faces.size()));
  const auto put = [&](auto value) {
    std::string bytes;
    append(bytes, value);
    if (bigEndian) std::reverse(bytes.begin(), bytes.end());
    s += bytes;
  };
  for (const glm::vec3& p : kQuadPositions) {
    put(p.x);
    put(p.y);
    put(p.z);
  }
  for (const auto& f : faces) {
    put(static_cast<uint8_t>(f.size()));
    for (int i : f) put(static_cast<int32_t>(i));
  }
  return s;
}

void expectQuadPly(const Scene& scene) {
  ASSERT_EQ(scene.triangleCount(), 2u);
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& m = scene.meshes[0];
  ASSERT_EQ(m.positions.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(m.positions[i].x, kQuadPositions[i].x, 1e-6f);
    EXPECT_NEAR(m.positions[i].y, kQuadPositions[i].y, 1e-6f);
  }
  EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  ASSERT_EQ(m.normals.size(), 4u);
  EXPECT_NEAR(std::abs(m.normals[0].z), 1.0f, 1e-5f);
}

TEST_F(LoaderTest, PlyAsciiAndBinary) {
  const Scene ascii = loadMeshFile(write("ascii.ply", asciiPly()));
  expectQuadPly(ascii);
  EXPECT_EQ(ascii.name, "ascii");
  ASSERT_EQ(ascii.meshes[0].uvs.size(), 4u);
  EXPECT_NEAR(ascii.meshes[0].uvs[2].x, 1.0f, 1e-6f);
  EXPECT_NEAR(ascii.meshes[0].uvs[2].y, 1.0f, 1e-6f);
  expectQuadPly(loadMeshFile(write("little.ply", binaryPly(false))));
  expectQuadPly(loadMeshFile(write("big.ply", binaryPly(true))));
  // Polygons are triangulated.
  const std::string quad = plyHeader("ascii", 4, 1) + "0 0 0\n2 0 0\n2 1 0\n0 1 0\n4 0 1 2 3\n";
  EXPECT_EQ(loadMeshFile(write("quad.ply", quad)).triangleCount(), 2u);
}

TEST_F(LoaderTest, MalformedPlyIsRejected) {
  const std::string ascii = asciiPly();
  const std::string binary = binaryPly(false);
  const std::string verts = "0 0 0\n2 0 0\n2 1 0\n0 1 0\n";
  const std::map<std::string, std::pair<std::string, std::string>> cases = {
      {"ascii-cut", {ascii.substr(0, ascii.size() - 6), "truncated"}},
      {"ascii-cut-in-vertices", {ascii.substr(0, ascii.find("2 1 0 1 1")), "ends in vertex 2"}},
      {"ascii-word", {plyHeader("ascii", 4, 2) + verts + "3 0 1 2\n3 0 x 3\n", "'x'"}},
      {"ascii-two-corners",
       {plyHeader("ascii", 4, 2) + verts + "3 0 1 2\n2 0 2\n", "face 1 has 2 vertices"}},
      {"ascii-range", {plyHeader("ascii", 4, 1) + verts + "3 0 1 4\n", "out of range"}},
      {"ascii-nan",
       {plyHeader("ascii", 4, 1) + "0 0 0\nnan 0 0\n2 1 0\n0 1 0\n3 0 1 2\n",
        "not a finite number"}},
      {"ascii-extra", {ascii + "1 2 3\n", "data continues"}},
      {"binary-cut", {binary.substr(0, binary.size() - 5), "truncated"}},
      {"binary-fewer-vertices", {binaryPly(false, 6), "truncated"}},
      {"binary-range", {binaryPly(false, 4, {{0, 1, 2}, {0, 2, 9}}), "vertex index 9"}},
      {"binary-line", {binaryPly(false, 4, {{0, 1, 2}, {0, 2}}), "face 1 has 2 vertices"}},
      {"header-cut", {ascii.substr(0, 40), "no end_header"}},
      {"header-only", {plyHeader("ascii", 4, 2), "truncated"}},
      {"not-ply", {"solid cube\n", "not a PLY file"}},
      {"point-cloud", {plyHeader("ascii", 4, 0) + verts, "no faces"}},
  };
  for (const auto& [name, c] : cases) {
    SCOPED_TRACE(name);
    expectMeshError(write(name + ".ply", c.first), c.second);
  }
}

TEST_F(LoaderTest, EveryPrefixOfABinaryPlyFails) {
  const std::string binary = binaryPly(false);
  for (size_t n = 0; n < binary.size(); ++n) {
    SCOPED_TRACE(n);
    const fs::path p = write("cut.ply", binary.substr(0, n));
    EXPECT_THROW(loadMeshFile(p), FileError);
  }
}

// ---- glTF ----

// The quad (positions, uvs, indices) as one binary buffer.
std::string quadBuffer(const std::vector<uint16_t>& indices = {0, 1, 2, 0, 2, 3}) {
  std::string b;
  for (const glm::vec3& p : kQuadPositions) {
    append(b, p.x);
    append(b, p.y);
    append(b, p.z);
  }
  const float uvs[] = {0, 0, 1, 0, 1, 1, 0, 1};
  for (float f : uvs) append(b, f);
  for (uint16_t i : indices) append(b, i);
  while (b.size() % 4) b.push_back('\0');
  return b;
}

// bufferUri: "" for GLB's binary chunk. imageUri: "" for no texture.
std::string quadGltfJson(size_t bufferLength, const std::string& bufferUri,
                         const std::string& imageUri = "", int mode = 4) {
  std::string uriField = bufferUri.empty() ? "" : ",\"uri\":\"" + bufferUri + "\"";
  std::string images, textureRef;
  if (!imageUri.empty()) {
    images = ",\"images\":[{\"uri\":\"" + imageUri + "\"}],\"textures\":[{\"source\":0}]";
    textureRef = ",\"baseColorTexture\":{\"index\":0}";
  }
  return R"({"asset":{"version":"2.0"},
  "buffers":[{"byteLength":)" +
         std::to_string(bufferLength) + uriField + R"(}],
  "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},
                 {"buffer":0,"byteOffset":48,"byteLength":32},
                 {"buffer":0,"byteOffset":80,"byteLength":12}],
  "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3",
                "min":[0,0,0],"max":[2,1,0]},
               {"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},
               {"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}],
  "materials":[{"name":"glass","alphaMode":"BLEND",
                "pbrMetallicRoughness":{"baseColorFactor":[0.2,0.4,0.6,0.5])" +
         textureRef +
         R"(}}],
  "meshes":[{"name":"quad","primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},
             "indices":2,"material":0,"mode":)" +
         std::to_string(mode) + R"(}]}],
  "nodes":[{"name":"root","translation":[1,2,3],"children":[1,2]},
           {"name":"big","mesh":0,"scale":[2,2,2]},
           {"name":"turned","mesh":0,"rotation":[0,0,0.70710678,0.70710678]}],
  "scenes":[{"nodes":[0]}],"scene":0)" +
         images + "}";
}

std::string glb(const std::string& json, const std::string& bin) {
  std::string j = json;
  while (j.size() % 4) j.push_back(' ');
  std::string out = "glTF";
  append(out, uint32_t{2});
  append(out, static_cast<uint32_t>(12 + 8 + j.size() + 8 + bin.size()));
  append(out, static_cast<uint32_t>(j.size()));
  append(out, uint32_t{0x4E4F534A});
  out += j;
  append(out, static_cast<uint32_t>(bin.size()));
  append(out, uint32_t{0x004E4942});
  out += bin;
  return out;
}

void expectQuadGltf(const Scene& scene) {
  ASSERT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.instances.size(), 2u);  // one mesh placed by two nodes
  EXPECT_EQ(scene.triangleCount(), 4u);
  const glm::mat4 root = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3));
  const glm::mat4 big = root * glm::scale(glm::mat4(1.0f), glm::vec3(2.0f));
  const glm::mat4 turned =
      root * glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 0, 1));
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      EXPECT_NEAR(scene.instances[0].transform[c][r], big[c][r], 1e-5f);
      EXPECT_NEAR(scene.instances[1].transform[c][r], turned[c][r], 1e-5f);
    }
  }
  const Mesh& m = scene.meshes[0];
  ASSERT_EQ(m.positions.size(), 4u);
  ASSERT_EQ(m.uvs.size(), 4u);
  expectVec(m.positions[1], {2, 0, 0});
  // glTF's v runs down the image; ours runs up.
  EXPECT_NEAR(m.uvs[0].y, 1.0f, 1e-6f);
  EXPECT_NEAR(m.uvs[2].y, 0.0f, 1e-6f);
  EXPECT_NEAR(m.uvs[2].x, 1.0f, 1e-6f);
  const Material& mat = scene.materials[m.material];
  EXPECT_EQ(mat.name, "glass");
  // glTF's factor is linear; materials hold sRGB, which decodes back to it.
  EXPECT_NEAR(srgbToLinear(double(mat.baseColor.r)), 0.2, 1e-6);
  EXPECT_NEAR(srgbToLinear(double(mat.baseColor.g)), 0.4, 1e-6);
  EXPECT_NEAR(srgbToLinear(double(mat.baseColor.b)), 0.6, 1e-6);
  // The factor's alpha counts once, whichever field carries it.
  EXPECT_NEAR(mat.baseColor.a * mat.opacity, 0.5f, 1e-6f);
}

TEST_F(LoaderTest, GltfWithEmbeddedBuffer) {
  const std::string buffer = quadBuffer();
  const std::string uri = "data:application/octet-stream;base64," + base64(buffer);
  const Scene scene = loadMeshFile(write("quad.gltf", quadGltfJson(buffer.size(), uri)));
  expectQuadGltf(scene);
  EXPECT_EQ(scene.name, "quad");
  EXPECT_FALSE(scene.views.empty());
}

TEST_F(LoaderTest, GltfWithExternalBufferAndTexture) {
  const std::string buffer = quadBuffer();
  write("quad.bin", buffer);
  writePng("tex/base.png");
  const Scene scene =
      loadMeshFile(write("quad.gltf", quadGltfJson(buffer.size(), "quad.bin", "tex/base.png")));
  expectQuadGltf(scene);
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.materials[scene.meshes[0].material].diffuseTexture, 0);
}

TEST_F(LoaderTest, GltfWithEmbeddedImage) {
  const std::string buffer = quadBuffer();
  const std::string png = read(writePng("embedded.png"));
  const std::string json =
      quadGltfJson(buffer.size(), "data:application/octet-stream;base64," + base64(buffer),
                   "data:image/png;base64," + base64(png));
  const Scene scene = loadMeshFile(write("img.gltf", json));
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].width(), 2);
  EXPECT_EQ(scene.materials[scene.meshes[0].material].diffuseTexture, 0);
}

TEST_F(LoaderTest, Glb) {
  const std::string buffer = quadBuffer();
  expectQuadGltf(loadMeshFile(write("quad.glb", glb(quadGltfJson(buffer.size(), ""), buffer))));
}

TEST_F(LoaderTest, MalformedGltfIsRejected) {
  const std::string buffer = quadBuffer();
  const std::string json = quadGltfJson(buffer.size(), "quad.bin");
  write("quad.bin", buffer);
  write("short.bin", buffer.substr(0, 40));
  write("badindex.bin", quadBuffer({0, 1, 2, 0, 2, 30}));
  std::string nanBuffer = buffer;
  const float nan = std::nanf("");
  std::memcpy(nanBuffer.data() + 4, &nan, 4);
  write("nan.bin", nanBuffer);
  const auto withBuffer = [&](const std::string& uri) { return quadGltfJson(buffer.size(), uri); };
  const std::string shortData =
      "data:application/octet-stream;base64," + base64(buffer.substr(0, 40));
  const std::map<std::string, std::pair<std::string, std::string>> cases = {
      {"truncated", {json.substr(0, json.size() / 2), "truncated JSON at line"}},
      {"garbage", {"{\"asset\": {\"version\": \"2.0\"}, oops}", "invalid JSON at line 1"}},
      {"not-gltf", {"{\"hello\": 1}", "asset.version"}},
      {"missing-bin", {withBuffer("gone.bin"), "buffer file 'gone.bin' not found"}},
      {"short-bin", {withBuffer("short.bin"), "only 40 bytes are present"}},
      {"short-data", {withBuffer(shortData), "only 40 bytes are present"}},
      {"index-range", {withBuffer("badindex.bin"), "out of range (4 vertices)"}},
      {"nan", {withBuffer("nan.bin"), "non-finite position"}},
      {"lines", {quadGltfJson(buffer.size(), "quad.bin", "", 1), "mode 1 (lines)"}},
      {"points", {quadGltfJson(buffer.size(), "quad.bin", "", 0), "mode 0 (points)"}},
  };
  for (const auto& [name, c] : cases) {
    SCOPED_TRACE(name);
    expectMeshError(write(name + ".gltf", c.first), c.second);
  }
  // Accessors that do not fit their views.
  std::string bigCount = json;
  bigCount.replace(bigCount.find("\"count\":4"), 9, "\"count\":40");
  expectMeshError(write("count.gltf", bigCount), "do not fit bufferView 0");
}

TEST_F(LoaderTest, EveryPrefixOfAGltfOrGlbFails) {
  const std::string buffer = quadBuffer();
  const std::string json =
      quadGltfJson(buffer.size(), "data:application/octet-stream;base64," + base64(buffer));
  for (size_t n = 0; n < json.size(); n += 7) {
    SCOPED_TRACE(n);
    EXPECT_THROW(loadMeshFile(write("cut.gltf", json.substr(0, n))), FileError);
  }
  const std::string binary = glb(quadGltfJson(buffer.size(), ""), buffer);
  for (size_t n = 0; n < binary.size(); ++n) {
    SCOPED_TRACE(n);
    EXPECT_THROW(loadMeshFile(write("cut.glb", binary.substr(0, n))), FileError);
  }
  expectMeshError(write("short.glb", binary.substr(0, binary.size() - 8)), "truncated GLB");
}

// ---- any mesh file ----

TEST_F(LoaderTest, FileLevelErrors) {
  expectMeshError(mDir / "absent.obj", "no such file");
  expectMeshError(write("mesh.stl", "solid x\n"), "unsupported extension '.stl'");
  expectMeshError(write("mesh.ply.gz", "\x1f\x8b"), "gzipped");
  fs::create_directories(mDir / "folder.obj");
  expectMeshError(mDir / "folder.obj", "not a regular file");
}

// ---- JSON scenes ----

class JsonSceneTest : public LoaderTest {
 protected:
  void SetUp() override {
    LoaderTest::SetUp();
    write("meshes/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    writePng("meshes/tex.png");
  }
};

TEST_F(JsonSceneTest, ObjectsTransformsMaterialsViews) {
  const fs::path path = write("scene.json", R"({
    // comments are allowed
    "name": "test scene",
    "size": [640, 480],
    "background": [0.1, 0.2, 0.3],
    "light": {"direction": [0, -1, 0], "color": [1, 1, 1], "ambient": [0.1, 0.1, 0.1]},
    "materials": [
      {"name": "glass", "color": [0.5, 0.5, 1.0, 0.8], "opacity": 0.25,
       "texture": "meshes/tex.png"},
      {"name": "plain", "color": [1, 0, 0]}
    ],
    "objects": [
      {"mesh": "meshes/tri.obj"},
      {"mesh": "meshes/tri.obj", "material": "glass",
       "transform": {"translate": [1, 2, 3], "rotate": [0, 90, 0], "scale": 2}},
      {"mesh": "meshes/tri.obj", "material": "plain",
       "transform": {"rotate": {"axis": [0, 0, 1], "angle": 90}, "scale": [1, 2, 3]}},
      {"mesh": "meshes/tri.obj",
       "matrix": [1, 0, 0, 5,  0, 1, 0, 6,  0, 0, 1, 7,  0, 0, 0, 1]}
    ],
    "views": [
      {"name": "front", "eye": [0, 0, 5], "target": [0, 0, 0], "fov": 40},
      {"name": "top", "projection": "orthographic", "eye": [0, 10, 0], "target": [0, 0, 0],
       "up": [0, 0, -1], "height": 4, "near": 1, "far": 20}
    ]
  })");
  const Scene scene = loadJsonScene(path, mData);
  EXPECT_EQ(scene.name, "test scene");
  EXPECT_EQ(scene.defaultWidth, 640);
  EXPECT_EQ(scene.defaultHeight, 480);
  EXPECT_EQ(scene.background, glm::vec4(0.1f, 0.2f, 0.3f, 1.0f));
  expectVec(scene.light.direction, {0, -1, 0});
  expectVec(scene.light.ambient, {0.1f, 0.1f, 0.1f});

  // The mesh file is read once and placed four times.
  EXPECT_EQ(scene.meshes.size(), 1u);
  ASSERT_EQ(scene.instances.size(), 4u);
  EXPECT_EQ(scene.triangleCount(), 4u);
  ASSERT_EQ(scene.textures.size(), 1u);

  const Instance& plain = scene.instances[0];
  EXPECT_EQ(plain.transform, glm::mat4(1.0f));
  EXPECT_FALSE(plain.material.has_value());

  const Instance& glass = scene.instances[1];
  ASSERT_TRUE(glass.material.has_value());
  const Material& glassMat = scene.materials[*glass.material];
  EXPECT_EQ(glassMat.name, "glass");
  EXPECT_FLOAT_EQ(glassMat.opacity, 0.25f);
  EXPECT_FLOAT_EQ(glassMat.baseColor.a, 0.8f);
  EXPECT_EQ(glassMat.diffuseTexture, 0);
  // T * R * S: (1, 0, 0) scales to (2, 0, 0), turns about y to (0, 0, -2), moves to (1, 2, 1).
  expectVec(glm::vec3(glass.transform * glm::vec4(1, 0, 0, 1)), {1, 2, 1});

  const Instance& turned = scene.instances[2];
  EXPECT_EQ(scene.materials[*turned.material].name, "plain");
  // (0, 1, 0) scales to (0, 2, 0), turns about z to (-2, 0, 0).
  expectVec(glm::vec3(turned.transform * glm::vec4(0, 1, 0, 1)), {-2, 0, 0});

  // Row-major matrix: translation in the last column.
  expectVec(glm::vec3(scene.instances[3].transform * glm::vec4(0, 0, 0, 1)), {5, 6, 7});

  ASSERT_EQ(scene.views.size(), 2u);
  const View* front = scene.findView("front");
  ASSERT_NE(front, nullptr);
  EXPECT_EQ(front->camera.projection, Projection::Perspective);
  EXPECT_FLOAT_EQ(front->camera.fovYDegrees, 40.0f);
  EXPECT_GT(front->camera.nearPlane, 0.0f);
  EXPECT_GT(front->camera.farPlane, 5.0f);  // derived from the bounds: reaches past the scene
  const View* top = scene.findView("top");
  ASSERT_NE(top, nullptr);
  EXPECT_EQ(top->camera.projection, Projection::Orthographic);
  EXPECT_FLOAT_EQ(top->camera.orthoHeight, 4.0f);
  EXPECT_FLOAT_EQ(top->camera.nearPlane, 1.0f);
  EXPECT_FLOAT_EQ(top->camera.farPlane, 20.0f);
  expectVec(top->camera.up, {0, 0, -1});
}

TEST_F(JsonSceneTest, DefaultsAndDispatch) {
  const fs::path path = write("minimal.json", R"({"objects": [{"mesh": "meshes/tri.obj"}]})");
  const Scene scene = loadSceneFile(path, mData);
  EXPECT_EQ(scene.name, "minimal");
  ASSERT_EQ(scene.views.size(), 1u);  // framing view
  EXPECT_EQ(scene.views[0].name, "default");
  EXPECT_EQ(loadSceneFile(mDir / "meshes/tri.obj", mData).triangleCount(), 1u);
}

TEST_F(JsonSceneTest, MeshesResolveThroughTheDataDirectory) {
  const fs::path data = mDir / "data";
  write("data/models/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const fs::path path = write("scenes/s.json", R"({"objects": [{"mesh": "models/tri.obj"}]})");
  const DataPaths paths{data, mDir / "cache"};
  EXPECT_EQ(loadJsonScene(path, paths).triangleCount(), 1u);
}

TEST_F(JsonSceneTest, LibraryObjects) {
  if (!isLibraryScene("tori")) GTEST_SKIP() << "the scene library has no 'tori' scene";
  const fs::path path = write("lib.json", R"({"objects": [
      {"library": "tori", "transform": {"translate": [10, 0, 0]}},
      {"mesh": "meshes/tri.obj"}]})");
  const Scene library = makeLibraryScene("tori", mData);
  const Scene scene = loadJsonScene(path, mData);
  EXPECT_EQ(scene.triangleCount(), library.triangleCount() + 1);
  EXPECT_EQ(scene.meshes.size(), library.meshes.size() + 1);
  const auto [lo, hi] = scene.bounds();
  const auto [libLo, libHi] = library.bounds();
  EXPECT_NEAR(hi.x, std::max(libHi.x + 10.0f, 1.0f), 1e-3f);
}

TEST_F(JsonSceneTest, ErrorsNameTheFileAndTheJsonPath) {
  const std::string mesh = R"("mesh": "meshes/tri.obj")";
  const auto scene = [&](const std::string& objectExtra, const std::string& top = "") {
    return "{" + top + R"("objects": [{)" + mesh + R"(}, {)" + mesh + objectExtra + "}]}";
  };
  const std::map<std::string, std::pair<std::string, std::string>> cases = {
      {"unknown-top", {scene("", R"("colour": 1, )"), "colour: unknown key"}},
      {"unknown-object", {scene(R"(, "meshh": 1)"), "objects[1].meshh: unknown key"}},
      {"scale",
       {scene(R"(, "transform": {"scale": [1, 2]})"),
        "objects[1].transform.scale: expected a number or 3 numbers"}},
      {"scale-zero", {scene(R"(, "transform": {"scale": 0})"), "zero scale"}},
      {"rotate", {scene(R"(, "transform": {"rotate": "up"})"), "objects[1].transform.rotate"}},
      {"translate",
       {scene(R"(, "transform": {"translate": [1, "a", 3]})"),
        "objects[1].transform.translate: expected 3 numbers"}},
      {"matrix", {scene(R"(, "matrix": [1, 2, 3])"), "objects[1].matrix: expected 16 numbers"}},
      {"both", {scene(R"(, "transform": {}, "matrix": [])"), "not both"}},
      {"material", {scene(R"(, "material": "gold")"), "objects[1].material: no material"}},
      {"mesh-and-library", {scene(R"(, "library": "tori")"), "exactly one of"}},
      {"size", {scene("", R"("size": [640, -1], )"), "size[1]"}},
      {"background", {scene("", R"("background": [2, 0, 0], )"), "background[0]"}},
      {"opacity",
       {scene("", R"("materials": [{"name": "a", "opacity": 2}], )"), "materials[0].opacity"}},
      {"duplicate-material",
       {scene("", R"("materials": [{"name": "a"}, {"name": "a"}], )"), "materials[1].name"}},
      {"view-key",
       {scene("", R"("views": [{"eye": [0, 0, 1], "fovy": 3}], )"), "views[0].fovy: unknown key"}},
      {"view-projection",
       {scene("", R"("views": [{"projection": "fisheye"}], )"), "views[0].projection"}},
      {"view-eye",
       {scene("", R"("views": [{"eye": [0, 0, 0], "target": [0, 0, 0]}], )"),
        "eye and target coincide"}},
      {"view-far", {scene("", R"("views": [{"near": 5, "far": 1}], )"), "views[0].far"}},
      {"no-objects", {R"({"name": "x"})", "objects: missing"}},
      {"empty-objects", {R"({"objects": []})", "objects: empty"}},
      {"not-object", {"[1, 2]", "expected an object"}},
      {"truncated", {R"({"objects": [{"mesh": "meshes/tri.o)", "truncated JSON at line 1"}},
      {"invalid", {"{\n  \"objects\": [}\n", "invalid JSON at line 2"}},
  };
  for (const auto& [name, c] : cases) {
    SCOPED_TRACE(name);
    expectSceneError(write(name + ".json", c.first), c.second);
  }
  expectSceneError(mDir / "absent.json", "no such file");
}

TEST_F(JsonSceneTest, MissingAndBrokenFilesAreNamed) {
  const fs::path missing = write("missing.json", R"({"objects": [{"mesh": "meshes/none.obj"}]})");
  expectFileError([&] { loadJsonScene(missing, mData); }, mDir / "meshes/none.obj",
                  "objects[0].mesh");
  write("meshes/broken.obj", "v 0 0 0\nv 1 0\n");
  const fs::path broken = write("broken.json", R"({"objects": [{"mesh": "meshes/broken.obj"}]})");
  expectFileError([&] { loadJsonScene(broken, mData); }, mDir / "meshes/broken.obj",
                  "line 2: vertex with 2 numbers");
  const fs::path texture = write("texture.json", R"({
      "materials": [{"name": "m", "texture": "meshes/none.png"}],
      "objects": [{"mesh": "meshes/tri.obj"}]})");
  expectFileError([&] { loadJsonScene(texture, mData); }, mDir / "meshes/none.png",
                  "materials[0].texture");
}

// ---- textures ----

TEST_F(LoaderTest, LoadTexture) {
  const Texture t = loadTexture(writePng("t.png"));
  ASSERT_EQ(t.width(), 2);
  ASSERT_EQ(t.height(), 2);
  EXPECT_EQ(t.levels().size(), 2u);
  EXPECT_TRUE(t.hasAlpha());
  // Top-left texel is red; in uv terms it sits at v = 0.75.
  const glm::vec4 c = t.sample({0.25f, 0.75f}, 0.0f);
  EXPECT_NEAR(c.r, 1.0f, 1e-6f);
  EXPECT_NEAR(c.g, 0.0f, 1e-6f);
  expectFileError([&] { loadTexture(mDir / "none.png"); }, mDir / "none.png", "no such file");
  const fs::path junk = write("junk.png", "not a png at all");
  expectFileError([&] { loadTexture(junk); }, junk, "cannot decode image");
  const std::string png = read(mDir / "t.png");
  const fs::path cut = write("cut.png", png.substr(0, png.size() / 2));
  EXPECT_THROW(loadTexture(cut), FileError);
}

// ---- data paths ----

TEST_F(LoaderTest, DataPathsFromEnvironment) {
  {
    ScopedEnv data("DEEPIMAGE_DATA", "/some/data");
    ScopedEnv cache("DEEPIMAGE_CACHE", "/some/cache");
    const DataPaths p = DataPaths::fromEnvironment();
    EXPECT_EQ(p.data, fs::path("/some/data"));
    EXPECT_EQ(p.cache, fs::path("/some/cache"));
  }
  {
    ScopedEnv cache("DEEPIMAGE_CACHE", nullptr);
    ScopedEnv xdg("XDG_CACHE_HOME", "/xdg");
    EXPECT_EQ(DataPaths::fromEnvironment().cache, fs::path("/xdg/deepimage"));
  }
  {
    ScopedEnv cache("DEEPIMAGE_CACHE", "");
    ScopedEnv xdg("XDG_CACHE_HOME", nullptr);
    ScopedEnv home("HOME", "/home/someone");
    EXPECT_EQ(DataPaths::fromEnvironment().cache, fs::path("/home/someone/.cache/deepimage"));
  }
  {
    // Without DEEPIMAGE_DATA: ../shared/data beside the working directory or the checkout.
    ScopedEnv data("DEEPIMAGE_DATA", nullptr);
    const DataPaths p = DataPaths::fromEnvironment();
    const fs::path beside = fs::path(DEEPIMAGE_SOURCE_DIR) / ".." / "shared" / "data";
    if (fs::is_directory(beside) || fs::is_directory(fs::current_path() / ".." / "shared/data")) {
      EXPECT_TRUE(fs::is_directory(p.data)) << p.data;
    } else {
      EXPECT_TRUE(p.data.empty()) << p.data;
    }
  }
}

TEST_F(LoaderTest, DataPathsRequireAndHas) {
  write("data/a.txt", "a");
  write("cache/b.txt", "b");
  const DataPaths p{mDir / "data", mDir / "cache"};
  EXPECT_TRUE(p.has("a.txt"));
  EXPECT_TRUE(p.has("b.txt"));
  EXPECT_FALSE(p.has("c.txt"));
  EXPECT_EQ(p.require("a.txt"), mDir / "data" / "a.txt");
  EXPECT_EQ(p.require("b.txt"), mDir / "cache" / "b.txt");
  try {
    p.require("stanford-dragon/dragon_vrip.ply");
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.path(), "stanford-dragon/dragon_vrip.ply");
    EXPECT_EQ(what.rfind("stanford-dragon/dragon_vrip.ply", 0), 0u) << what;
    EXPECT_NE(what.find((mDir / "data" / "stanford-dragon/dragon_vrip.ply").string()),
              std::string::npos)
        << what;
    EXPECT_NE(what.find((mDir / "cache" / "stanford-dragon/dragon_vrip.ply").string()),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("DEEPIMAGE_DATA"), std::string::npos) << what;
    EXPECT_NE(what.find("scripts/install-deps.sh"), std::string::npos) << what;
  }
  const DataPaths noData{fs::path(), mDir / "cache"};
  EXPECT_TRUE(noData.has("b.txt"));
  EXPECT_THROW(noData.require("a.txt"), FileError);
}

// ---- real meshes, when present ----

// ---- hostile input (issue 15) ----

// A glTF whose node i lists node i+1 twice: 2^depth copies of the last node's quad once
// expanded, from a file of a few hundred bytes.
std::string sharedChildrenGltf(int depth, size_t bufferLength, const std::string& uri) {
  std::string nodes;
  for (int i = 0; i < depth; ++i)
    nodes += "{\"children\":[" + std::to_string(i + 1) + "," + std::to_string(i + 1) + "]},";
  nodes += "{\"mesh\":0}";
  return R"({"asset":{"version":"2.0"},
  "buffers":[{"byteLength":)" +
         std::to_string(bufferLength) + R"(,"uri":")" + uri + R"("}],
  "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},
                 {"buffer":0,"byteOffset":80,"byteLength":12}],
  "accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3",
                "min":[0,0,0],"max":[2,1,0]},
               {"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}],
  "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
  "nodes":[)" +
         nodes + R"(],"scenes":[{"nodes":[0]}],"scene":0})";
}

TEST_F(LoaderTest, GltfSharedChildrenAreCountedBeforeExpanding) {
  const std::string buffer = quadBuffer();
  write("quad.bin", buffer);
  // Three levels: eight copies of the quad, as assimp expands them.
  const Scene small =
      loadMeshFile(write("small.gltf", sharedChildrenGltf(3, buffer.size(), "quad.bin")));
  EXPECT_EQ(small.instances.size(), 8u);
  EXPECT_EQ(small.triangleCount(), 16u);
  // Twenty-two levels: four million copies. Refused with the counts, before any expanding.
  const auto start = std::chrono::steady_clock::now();
  expectMeshError(write("bomb.gltf", sharedChildrenGltf(22, buffer.size(), "quad.bin")),
                  "expands to 8388607 node instances and 8388608 triangles");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  // A cycle never ends: refused too.
  std::string cycle = sharedChildrenGltf(1, buffer.size(), "quad.bin");
  cycle.replace(cycle.find("{\"mesh\":0}"), 10, "{\"mesh\":0,\"children\":[0]}");
  expectMeshError(write("cycle.gltf", cycle), "its own descendant");
}

// A PNG of `width` x `height` grey texels, written row by row: no image of that size in memory.
fs::path wideGreyPng(const fs::path& path, int width, int height) {
  std::vector<uint8_t> grey(size_t(width) * height, 128);
  EXPECT_NE(stbi_write_png(path.string().c_str(), width, height, 1, grey.data(), width), 0);
  return path;
}

TEST_F(LoaderTest, TexturesOverTheLimitAreRefusedFromTheHeader) {
  const fs::path wide = wideGreyPng(mDir / "wide.png", 16385, 1);
  expectFileError([&] { loadTexture(wide); }, wide, "16385x1 texels; textures are limited");
  // A header that claims 23000x23000 (2 GB of RGBA) over a few bytes of data: refused for
  // what it claims, not for its broken data, so nothing is allocated for it.
  std::string png = read(wideGreyPng(mDir / "small.png", 4, 4));
  const auto be32 = [](uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  };
  png.replace(16, 8, be32(23000) + be32(23000));  // IHDR's width and height
  uint32_t crc = 0xffffffffu;  // the chunk's CRC-32 over its type and data, bytes 12..28
  for (size_t i = 12; i < 29; ++i) {
    crc ^= uint8_t(png[i]);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  png.replace(29, 4, be32(~crc));
  const fs::path bomb = write("bomb.png", png);
  expectFileError([&] { loadTexture(bomb); }, bomb, "23000x23000 texels");
  EXPECT_EQ(loadTexture(wideGreyPng(mDir / "edge.png", 16384, 1)).width(), 16384);
}

TEST_F(LoaderTest, ATextureUnderSeveralNamesLoadsOnce) {
  writePng("tex/a.png");
  fs::create_hard_link(mDir / "tex/a.png", mDir / "tex/b.png");
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
  write("m.mtl",
        "newmtl one\nmap_Kd tex/a.png\nnewmtl two\nmap_Kd tex/b.png\n"
        "newmtl three\nmap_Kd tex/../tex/a.png\n");
  const Scene obj = loadMeshFile(write("m.obj", "mtllib m.mtl\n" + tri +
                                                    "usemtl one\nf 1/1 2/2 3/3\n"
                                                    "usemtl two\nf 1/1 3/3 2/2\n"
                                                    "usemtl three\nf 2/2 1/1 3/3\n"));
  EXPECT_EQ(obj.textures.size(), 1u);
  // A JSON scene: its own materials and the mesh file's name the same file.
  write("o.obj", "mtllib m.mtl\n" + tri + "usemtl one\nf 1/1 2/2 3/3\n");
  const Scene json = loadJsonScene(write("s.json", R"({
      "materials": [{"name": "x", "texture": "tex/b.png"}, {"name": "y", "texture": "tex/a.png"}],
      "objects": [{"mesh": "o.obj"}, {"mesh": "o.obj", "material": "x"}]})"),
                                   mData);
  EXPECT_EQ(json.textures.size(), 1u);
  for (const Material& m : json.materials)
    if (m.diffuseTexture >= 0) {
      EXPECT_EQ(m.diffuseTexture, 0) << m.name;
    }
}

TEST_F(LoaderTest, MalformedJsonValuesAreFileErrors) {
  write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  expectSceneError(write("a.json", R"({"objects": [{"mesh": "tri.obj",
      "transform": {"translate": [0, 1e400, 0]}}]})"),
                   "objects[0].transform.translate[1]: number out of range");
  expectSceneError(write("b.json", R"({"objects": [{"mesh": "tri.obj"}],
      "views": [{"eye": [0, 0, 1], "fov": -1e999}]})"),
                   "views[0].fov: number out of range");
  expectSceneError(write("c.json", R"({"objects": [{"mesh": "tri.obj",
      "matrix": [3e38, 0, 0, 3e38,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]}]})"),
                   "objects[0].matrix: places the mesh's positions out of the float range");
  const std::string buffer = quadBuffer();
  std::string gltf =
      quadGltfJson(buffer.size(), "data:application/octet-stream;base64," + base64(buffer));
  gltf.replace(gltf.find("[2,1,0]"), 7, "[2,1e999,0]");
  expectMeshError(write("max.gltf", gltf), "\"max\": a number out of range");
  // A node's matrix that takes the mesh out of the float range.
  gltf = quadGltfJson(buffer.size(), "data:application/octet-stream;base64," + base64(buffer));
  gltf.replace(gltf.find("\"scale\":[2,2,2]"), 15, "\"scale\":[3e38,3e38,3e38]");
  gltf.replace(gltf.find("\"translation\":[1,2,3]"), 21, "\"translation\":[3e38,0,0]");
  expectMeshError(write("far.gltf", gltf), "out of the float range");
}

TEST_F(LoaderTest, ReferencesOutsideTheFolderAreRefusedUnlessAllowed) {
  write("outside/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  writePng("outside/t.png");
  write("outside/lib.mtl", "newmtl m\nmap_Kd t.png\n");
  write("scene/sub/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string abs = (mDir / "outside/t.png").string();
  const std::vector<std::pair<fs::path, std::string>> cases = {
      {write("scene/rel.json", R"({"objects": [{"mesh": "../outside/tri.obj"}]})"), "mesh"},
      {write("scene/tex.json", R"({"materials": [{"name": "m", "texture": ")" + abs +
                                   R"("}], "objects": [{"mesh": "sub/tri.obj"}]})"),
       "texture"},
      {write("scene/mtl.obj", "mtllib ../outside/lib.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
       "material library"},
      {write("scene/abs.mtl.obj",
             "mtllib abs.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"
             "usemtl m\nf 1/1 2/1 3/1\n"),
       "texture"}};
  write("scene/abs.mtl", "newmtl m\nmap_Kd " + abs + "\n");
  // A link inside the folder to a file outside it is outside too.
  fs::create_symlink(mDir / "outside/tri.obj", mDir / "scene/link.obj");
  const fs::path viaLink = write("scene/link.json", R"({"objects": [{"mesh": "link.obj"}]})");
  for (const auto& [file, what] : cases) {
    const auto load = [&, file = file] { loadSceneFile(file, mData); };
    expectFileError(load, file, "lies outside the scene file's folder");
    expectFileError(load, file, what);
  }
  expectFileError([&] { loadSceneFile(viaLink, mData); }, viaLink, "outside");
  setAllowOutsidePaths(true);
  for (const auto& [file, what] : cases) EXPECT_EQ(loadSceneFile(file, mData).triangleCount(), 1u);
  setAllowOutsidePaths(false);
  EXPECT_EQ(
      loadSceneFile(write("scene/in.json", R"({"objects": [{"mesh": "sub/tri.obj"}]})"), mData)
          .triangleCount(),
      1u);
}

TEST_F(LoaderTest, PrintableEscapesControlBytesAndCutsLongText) {
  EXPECT_EQ(printable("a\x1b]0;x\x07z"), "a\\x1b]0;x\\x07z");
  EXPECT_EQ(printable("caf\xc3\xa9"), "caf\xc3\xa9");  // UTF-8 stays
  EXPECT_EQ(printable("\xc2\x9b"
                      "2J"),
            "\\xc2\\x9b"
            "2J");  // C1 CSI does not
  EXPECT_EQ(printable("\xff\xfe"), "\\xff\\xfe");
  const std::string cut = printable(std::string(100000, 'a'), 256);
  EXPECT_LE(cut.size(), 256u);
  EXPECT_NE(cut.find("..."), std::string::npos);
  try {
    throw FileError(std::string(5000, 'p') + "\n", "problem");
  } catch (const FileError& e) {
    EXPECT_LT(std::string(e.what()).size(), 300u);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST(RealMeshTest, StanfordBunny) {
  const DataPaths data = DataPaths::fromEnvironment();
  if (!data.has("stanford-bunny/bunny.obj"))
    GTEST_SKIP() << "stanford-bunny/bunny.obj is not in the data directory (" << data.data
                 << "); set DEEPIMAGE_DATA";
  const Scene scene = loadMeshFile(data.require("stanford-bunny/bunny.obj"));
  EXPECT_EQ(scene.triangleCount(), 69451u);
  EXPECT_EQ(scene.name, "bunny");
  ASSERT_FALSE(scene.meshes.empty());
  EXPECT_EQ(scene.meshes[0].normals.size(), scene.meshes[0].positions.size());
  const auto [lo, hi] = scene.bounds();
  EXPECT_LT(lo.x, hi.x);
}

TEST(RealMeshTest, StanfordDragon) {
  const DataPaths data = DataPaths::fromEnvironment();
  if (!data.has("stanford-dragon/dragon_vrip_res4.ply"))
    GTEST_SKIP() << "the Stanford dragon is not in the cache (" << data.cache
                 << "); run scripts/install-deps.sh";
  EXPECT_EQ(loadMeshFile(data.require("stanford-dragon/dragon_vrip_res4.ply")).triangleCount(),
            11102u);
  if (data.has("stanford-dragon/dragon_vrip.ply")) {
    EXPECT_EQ(loadMeshFile(data.require("stanford-dragon/dragon_vrip.ply")).triangleCount(),
              871414u);
  }
}

TEST(RealMeshTest, CrytekSponzaTextures) {
  const DataPaths data = DataPaths::fromEnvironment();
  if (!data.has("crytek-sponza-partial/sponza.obj"))
    GTEST_SKIP() << "crytek-sponza-partial/sponza.obj is not in the data directory";
  testing::internal::CaptureStderr();  // the partial data set misses some textures
  const Scene scene = loadMeshFile(data.require("crytek-sponza-partial/sponza.obj"));
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(scene.triangleCount(), 236809u);
  EXPECT_GT(scene.textures.size(), 10u);
}

}  // namespace
}  // namespace deepimage
