// The plain OBJ reader (ObjPlainParser.h) against assimp's: for files inside its subset the
// whole scene (materials, textures, meshes, every float's bits, instances) must be what the
// assimp path gives (DEEPIMAGE_OBJ_VIA_ASSIMP=1); files outside it must be declined; errors
// must read the same either way. Also the atrium when the data set is present.
#include <gtest/gtest.h>
#include <stb/stb_image_write.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ScopedEnv.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"
#include "scene/loaders/LoaderDetail.h"
#include "scene/loaders/ObjPlainParser.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;
using test::ScopedEnv;

template <typename T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (size_t i = 0; i < a.materials.size(); ++i) {
    SCOPED_TRACE("material " + std::to_string(i));
    EXPECT_EQ(a.materials[i].name, b.materials[i].name);
    EXPECT_EQ(std::memcmp(&a.materials[i].baseColor, &b.materials[i].baseColor, 16), 0);
    EXPECT_EQ(std::memcmp(&a.materials[i].opacity, &b.materials[i].opacity, 4), 0);
    EXPECT_EQ(a.materials[i].diffuseTexture, b.materials[i].diffuseTexture);
  }
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (size_t i = 0; i < a.textures.size(); ++i) {
    EXPECT_EQ(a.textures[i].name(), b.textures[i].name());
    EXPECT_TRUE(sameBytes(a.textures[i].texels(), b.textures[i].texels()));
  }
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t i = 0; i < a.meshes.size(); ++i) {
    SCOPED_TRACE("mesh " + std::to_string(i) + " " + a.meshes[i].name);
    EXPECT_EQ(a.meshes[i].name, b.meshes[i].name);
    EXPECT_EQ(a.meshes[i].material, b.meshes[i].material);
    EXPECT_TRUE(sameBytes(a.meshes[i].positions, b.meshes[i].positions));
    EXPECT_TRUE(sameBytes(a.meshes[i].normals, b.meshes[i].normals));
    EXPECT_TRUE(sameBytes(a.meshes[i].uvs, b.meshes[i].uvs));
    EXPECT_TRUE(sameBytes(a.meshes[i].indices, b.meshes[i].indices));
  }
  ASSERT_EQ(a.instances.size(), b.instances.size());
  for (size_t i = 0; i < a.instances.size(); ++i) {
    EXPECT_EQ(a.instances[i].mesh, b.instances[i].mesh);
    EXPECT_EQ(a.instances[i].transform, b.instances[i].transform);
    EXPECT_EQ(a.instances[i].material, b.instances[i].material);
  }
  ASSERT_EQ(a.views.size(), b.views.size());
}

Scene loadViaAssimp(const fs::path& path) {
  ScopedEnv viaAssimp("DEEPIMAGE_OBJ_VIA_ASSIMP", "1");
  return loadMeshFile(path);
}

bool accepted(const fs::path& path) {
  return detail::readPlainObj(path, detail::readFileBytes(path)).has_value();
}

class ObjPlainParserTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    mDir = fs::temp_directory_path() / ("deepimage-objplain-test-" + std::to_string(getpid()) +
                                        "-" + std::to_string(counter++));
    fs::remove_all(mDir);
    fs::create_directories(mDir);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(mDir, ec);
  }
  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path p = mDir / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  void writePng(const std::string& name) const {
    const uint8_t rgba[16] = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 128};
    ASSERT_NE(stbi_write_png((mDir / name).string().c_str(), 2, 2, 4, rgba, 8), 0);
  }
  // The plain reader takes the file, and gives assimp's scene.
  void expectSameAsAssimp(const fs::path& obj) const {
    SCOPED_TRACE(obj.filename().string());
    ASSERT_TRUE(accepted(obj));
    testing::internal::CaptureStderr();
    const Scene plain = loadMeshFile(obj);
    const std::string plainWarnings = testing::internal::GetCapturedStderr();
    testing::internal::CaptureStderr();
    const Scene assimp = loadViaAssimp(obj);
    EXPECT_EQ(plainWarnings, testing::internal::GetCapturedStderr());
    expectSameScene(plain, assimp);
  }
  fs::path mDir;
};

constexpr const char* kMtl =
    "# materials\n"
    "newmtl red\nKd 1 0 0\nd 0.25\nKa 0.1 0.1 0.1\nillum 2\n"
    "newmtl textured\nmap_Kd checker.png\nNs 10\n"  // no Kd: assimp's grey
    "newmtl alone\nKd 0 0 0\nmap_Kd checker.png\n"
    "newmtl missing\nKd 0.3 0.6 0.9\nmap_Kd nowhere.png\nbump bump.png\n"
    "newmtl last\nKd 0.123456789 1e-2 .5\n";

TEST_F(ObjPlainParserTest, ObjectsAndMaterialSwitchesAsAssimpSplitsThem) {
  writePng("checker.png");
  write("m.mtl", kMtl);
  const fs::path obj =
      write("split.obj",
            "# a comment\nmtllib m.mtl\n"
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -2.5 3. 1e-3\nv -.5 0.1000000000000000055 "
            "123456.789\nv 0.30000001192092896 -7.25e2 1E+1\n"
            "vt 0 0\nvt 1 0 0\nvt 1 1\nvt 0 1 0.5\n"
            "vn 0 0 1\nvn 0 0 2\nvn 0.6 0.8 0\n"
            // The last material of the library is current before any usemtl.
            "o first\nf 1/1/1 2/2/1 3/3/1\n"
            "usemtl red\nf 1/1/1 3/3/2 4/4/2\n"
            "usemtl textured\nf -7/-4/-3 -6/-3/-2 -5/-2/-1\n"  // a new mesh, named after it
            "usemtl textured\nf 5/1/3 6/2/3 7/3/3\n"           // the same material: nothing changes
            "\n"
            "o second\nf 1/1/1 3/3/1 4/4/1\n"  // keeps the current material
            "usemtl alone\nusemtl missing\nf 2/2/1 3/3/1 4/4/1\n"
            "o empty\no third\nusemtl alone\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n");
  expectSameAsAssimp(obj);
  testing::internal::CaptureStderr();
  const Scene scene = loadMeshFile(obj);
  testing::internal::GetCapturedStderr();
  std::string meshes;
  for (const Mesh& m : scene.meshes)
    meshes += m.name + ":" + scene.materials[m.material].name + " ";
  EXPECT_EQ(meshes,
            "first:last red:red textured:textured second:textured alone:missing third:alone ");
}

TEST_F(ObjPlainParserTest, CornerFormsAndDefaultMaterial) {
  const std::string v = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\n";
  // Positions only: normals generated; no library: assimp's DefaultMaterial alone.
  expectSameAsAssimp(
      write("v.obj", v + "o a\nusemtl DefaultMaterial\nf 1 2 3\nf 1 3 4\nf 1 4 5\n"));
  expectSameAsAssimp(
      write("vn.obj", v + "vn 0 0 1\nvn 1 0 0\no a\nusemtl DefaultMaterial\nf 1//1 2//1 3//2\n"));
  expectSameAsAssimp(write(
      "vt.obj", v + "vt 0.25 0.75\nvt 1 1\no a\nusemtl DefaultMaterial\nf 1/1 2/2 3/1\nf 3/2 4/1 "
                    "5/2\n"));
}

TEST_F(ObjPlainParserTest, OutsideTheSubsetIsLeftToAssimp) {
  write("m.mtl", "newmtl a\nKd 1 1 1\n");
  write("tr.mtl", "newmtl a\nTr 0.5\n");
  write("indented.mtl", "newmtl a\n\tKd 1 1 1\n");
  const std::string v = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  const std::string head = "mtllib m.mtl\n" + v;
  const std::pair<const char*, std::string> declined[] = {
      {"quad", head + "o a\nusemtl a\nf 1 2 3 4\n"},
      {"group", head + "g a\nusemtl a\nf 1 2 3\n"},
      {"smoothing", head + "o a\nusemtl a\ns 1\nf 1 2 3\n"},
      {"no-usemtl", head + "o a\nf 1 2 3\n"},
      {"no-object", head + "usemtl a\nf 1 2 3\n"},
      {"no-library", v + "o a\nusemtl a\nf 1 2 3\n"},
      {"unknown-material", head + "o a\nusemtl b\nf 1 2 3\n"},
      {"object-again", head + "o a\nusemtl a\nf 1 2 3\no b\nf 1 2 3\no a\nf 1 2 3\n"},
      {"mixed-forms", head + "vn 0 0 1\no a\nusemtl a\nf 1 2 3\nf 1//1 2//1 3//1\n"},
      {"crlf", "mtllib m.mtl\r\n" + v + "o a\nusemtl a\nf 1 2 3\n"},
      {"indented", head + "o a\nusemtl a\n  f 1 2 3\n"},
      {"leading-point", head + "v .5 0 0\no a\nusemtl a\nf 1 2 3\n"},  // assimp drops it
      {"vertex-colour", "mtllib m.mtl\nv 0 0 0 1 0 0\nv 1 0 0\nv 1 1 0\no a\nusemtl a\nf 1 2 3\n"},
      {"tr", "mtllib tr.mtl\n" + v + "o a\nusemtl a\nf 1 2 3\n"},
      {"indented-mtl", "mtllib indented.mtl\n" + v + "o a\nusemtl a\nf 1 2 3\n"},
      {"two-libraries", "mtllib m.mtl\nmtllib m.mtl\n" + v + "o a\nusemtl a\nf 1 2 3\n"},
      {"library-late", v + "o a\nmtllib m.mtl\nusemtl a\nf 1 2 3\n"},
  };
  for (const auto& [name, text] : declined) {
    SCOPED_TRACE(name);
    const fs::path obj = write(std::string(name) + ".obj", text);
    EXPECT_FALSE(accepted(obj));
    // ... and assimp loads it, or refuses it (leading blanks) as before.
    testing::internal::CaptureStderr();
    try {
      EXPECT_GT(loadMeshFile(obj).triangleCount(), 0u);
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("assimp"), std::string::npos) << e.what();
    }
    testing::internal::GetCapturedStderr();
  }
  // The same file inside the subset is taken.
  EXPECT_TRUE(accepted(write("ok.obj", head + "o a\nusemtl a\nf 1 2 3\n")));
}

// Textures decode while the OBJ is read (prefetchTextures): one that fails still warns as
// before, after the load, and leaves its material untextured; a good one is used.
TEST_F(ObjPlainParserTest, PrefetchedTexturesWarnAndLoadAsBefore) {
  writePng("good.png");
  write("broken.png", "not a png at all");
  write("t.mtl", "newmtl b\nKd 1 1 1\nmap_Kd broken.png\nnewmtl g\nKd 1 1 1\nmap_Kd good.png\n");
  const fs::path obj = write("t.obj",
                             "mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\n"
                             "o a\nusemtl b\nf 1/1 2/1 3/1\no c\nusemtl g\nf 1/1 3/1 2/1\n");
  expectSameAsAssimp(obj);
  testing::internal::CaptureStderr();
  const Scene scene = loadMeshFile(obj);
  const std::string warnings = testing::internal::GetCapturedStderr();
  EXPECT_NE(warnings.find("texture of material 'b' unusable: " + (mDir / "broken.png").string()),
            std::string::npos)
      << warnings;
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0].width(), 2);
  for (const Material& m : scene.materials) {
    if (m.name == "b") {
      EXPECT_EQ(m.diffuseTexture, -1);
    }
    if (m.name == "g") {
      EXPECT_EQ(m.diffuseTexture, 0);
    }
  }
}

TEST_F(ObjPlainParserTest, ErrorsReadAsAssimpsPathGivesThem) {
  write("m.mtl", "newmtl a\nKd 1 1 1\n");
  // Finite as a double (checkObjFile), infinite as assimp's float.
  const fs::path obj =
      write("huge.obj", "mtllib m.mtl\nv 0 0 0\nv 1e39 0 0\nv 0 1 0\no big\nusemtl a\nf 1 2 3\n");
  ASSERT_TRUE(accepted(obj));
  std::string plain, assimp;
  try {
    loadMeshFile(obj);
  } catch (const FileError& e) {
    plain = e.what();
  }
  try {
    loadViaAssimp(obj);
  } catch (const FileError& e) {
    assimp = e.what();
  }
  EXPECT_NE(plain.find("non-finite position"), std::string::npos) << plain;
  EXPECT_EQ(plain, assimp);
}

TEST(ObjPlainParserRealMesh, AtriumIsReadAsAssimpReadsIt) {
  const DataPaths data = DataPaths::fromEnvironment();
  if (!data.has("crytek-sponza-partial/sponza.obj"))
    GTEST_SKIP() << "crytek-sponza-partial/sponza.obj is not in the data directory";
  const fs::path obj = data.require("crytek-sponza-partial/sponza.obj");
  ASSERT_TRUE(accepted(obj));
  testing::internal::CaptureStderr();  // the partial data set misses some textures
  const Scene plain = loadMeshFile(obj);
  const Scene assimp = loadViaAssimp(obj);
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(plain.triangleCount(), 236809u);
  expectSameScene(plain, assimp);
}

}  // namespace
}  // namespace deepimage
