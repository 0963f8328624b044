// The mesh cache (issue 16 item 4): a warm load gives the scene of a cold one, array for array
// and fragment for fragment; damaged entries are ignored and rewritten; a changed input is
// noticed; DEEPIMAGE_NO_CACHE=1 writes nothing.
#include <gtest/gtest.h>
#include <stb/stb_image_write.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "ScopedEnv.h"
#include "TestScenes.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

using test::ScopedEnv;

class MeshCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    mDir = fs::temp_directory_path() / ("deepimage-meshcache-test-" + std::to_string(getpid()));
    fs::remove_all(mDir);
    fs::create_directories(mDir / "cache");
    mCacheEnv.emplace("DEEPIMAGE_CACHE", (mDir / "cache").c_str());
    mNoCacheEnv.emplace("DEEPIMAGE_NO_CACHE", nullptr);
  }
  void TearDown() override {
    mCacheEnv.reset();
    mNoCacheEnv.reset();
    std::error_code ec;
    fs::remove_all(mDir, ec);
  }

  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path p = mDir / name;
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
  // A 4x4 texture with partial alpha, so that the mip chain has three levels.
  void writePng(const std::string& name, uint8_t seed) const {
    uint8_t rgba[64];
    for (int i = 0; i < 64; ++i) rgba[i] = uint8_t(seed + i * 37);
    ASSERT_NE(stbi_write_png((mDir / name).c_str(), 4, 4, 4, rgba, 16), 0);
  }
  fs::path writeQuad() const {
    writePng("tex.png", 11);
    write("quad.mtl",
          "newmtl a\nKd 0.8 0.6 0.4\nd 0.5\nmap_Kd tex.png\nnewmtl b\nKd 0.2 0.3 0.9\n"
          "map_Kd gone.png\n");
    return write("quad.obj",
                 "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
                 "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                 "usemtl a\nf 1/1 2/2 3/3 4/4\nusemtl b\nf 1/1 2/2 5/3\nf 2/2 3/3 5/4\n");
  }
  std::vector<fs::path> entries() const {
    std::vector<fs::path> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(mDir / "cache" / "meshes", ec))
      out.push_back(e.path());
    return out;
  }

  fs::path mDir;
  std::optional<ScopedEnv> mCacheEnv, mNoCacheEnv;
};

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// Every array and field the loader fills, bit for bit, and the image rendered from each.
void expectIdentical(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (size_t i = 0; i < a.meshes.size(); ++i) {
    const Mesh &x = a.meshes[i], &y = b.meshes[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_TRUE(sameBytes(x.positions, y.positions)) << "mesh " << i;
    EXPECT_TRUE(sameBytes(x.normals, y.normals)) << "mesh " << i;
    EXPECT_TRUE(sameBytes(x.uvs, y.uvs)) << "mesh " << i;
    EXPECT_TRUE(sameBytes(x.indices, y.indices)) << "mesh " << i;
    EXPECT_EQ(x.material, y.material);
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (size_t i = 0; i < a.materials.size(); ++i) {
    EXPECT_EQ(a.materials[i].name, b.materials[i].name);
    EXPECT_EQ(std::memcmp(&a.materials[i].baseColor, &b.materials[i].baseColor, 16), 0);
    EXPECT_EQ(std::bit_cast<uint32_t>(a.materials[i].opacity),
              std::bit_cast<uint32_t>(b.materials[i].opacity));
    EXPECT_EQ(a.materials[i].diffuseTexture, b.materials[i].diffuseTexture);
  }
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (size_t i = 0; i < a.textures.size(); ++i) {
    EXPECT_EQ(a.textures[i].name(), b.textures[i].name());
    EXPECT_EQ(a.textures[i].hasAlpha(), b.textures[i].hasAlpha());
    EXPECT_TRUE(sameBytes(a.textures[i].texels(), b.textures[i].texels()));
    ASSERT_EQ(a.textures[i].levels().size(), b.textures[i].levels().size());
    for (size_t l = 0; l < a.textures[i].levels().size(); ++l) {
      EXPECT_EQ(a.textures[i].levels()[l].width, b.textures[i].levels()[l].width);
      EXPECT_EQ(a.textures[i].levels()[l].height, b.textures[i].levels()[l].height);
      EXPECT_EQ(a.textures[i].levels()[l].offset, b.textures[i].levels()[l].offset);
    }
  }
  ASSERT_EQ(a.instances.size(), b.instances.size());
  for (size_t i = 0; i < a.instances.size(); ++i) {
    EXPECT_EQ(a.instances[i].mesh, b.instances[i].mesh);
    EXPECT_EQ(std::memcmp(&a.instances[i].transform, &b.instances[i].transform, 64), 0);
    EXPECT_EQ(a.instances[i].material, b.instances[i].material);
  }
  ASSERT_EQ(a.views.size(), b.views.size());
  ASSERT_FALSE(a.views.empty());
  const DeepImage ia = test::captureAll(a, a.views[0], 48, 32, 1, Shading::Lit);
  const DeepImage ib = test::captureAll(b, b.views[0], 48, 32, 1, Shading::Lit);
  EXPECT_GT(ia.fragments().size(), 0u);
  EXPECT_TRUE(sameBytes(ia.offsets(), ib.offsets()));
  EXPECT_TRUE(sameBytes(ia.fragments(), ib.fragments()));
}

TEST_F(MeshCacheTest, WarmLoadIsIdenticalToCold) {
  const fs::path obj = writeQuad();
  const Scene cold = loadMeshFile(obj);
  ASSERT_EQ(entries().size(), 1u);
  const auto written = fs::last_write_time(entries()[0]);
  const Scene warm = loadMeshFile(obj);
  EXPECT_EQ(fs::last_write_time(entries()[0]), written);  // read, not rewritten
  expectIdentical(cold, warm);
  EXPECT_EQ(cold.textures.size(), 1u);
}

TEST_F(MeshCacheTest, DamagedEntryIsIgnoredAndRewritten) {
  const fs::path obj = writeQuad();
  const Scene cold = loadMeshFile(obj);
  ASSERT_EQ(entries().size(), 1u);
  const fs::path entry = entries()[0];
  const std::string good = read(entry);
  // One flipped byte near the end (texels, instances), then a truncation, then garbage.
  for (int damage = 0; damage < 3; ++damage) {
    std::string bad = good;
    if (damage == 0) bad[bad.size() - 30] ^= 0x40;
    if (damage == 1) bad.resize(bad.size() / 2);
    if (damage == 2) bad = "not a cache entry";
    write(fs::relative(entry, mDir).string(), bad);
    const Scene again = loadMeshFile(obj);
    expectIdentical(cold, again);
    EXPECT_EQ(read(entry), good) << "damage " << damage << ": entry not rewritten";
  }
}

TEST_F(MeshCacheTest, ChangedOrAppearingInputIsNoticed) {
  const fs::path obj = writeQuad();
  const Scene before = loadMeshFile(obj);
  writePng("tex.png", 99);  // same size, other texels
  const Scene changed = loadMeshFile(obj);
  ASSERT_EQ(changed.textures.size(), 1u);
  EXPECT_FALSE(sameBytes(before.textures[0].texels(), changed.textures[0].texels()));
  EXPECT_EQ(changed.textures[0].texels(), loadTexture(mDir / "tex.png").texels());
  writePng("gone.png", 5);  // a texture that was missing now exists
  const Scene appeared = loadMeshFile(obj);
  EXPECT_EQ(appeared.textures.size(), 2u);
  // And the mesh file itself.
  write("quad.obj", read(obj) + "f 1/1 3/3 5/4\n");
  EXPECT_EQ(loadMeshFile(obj).triangleCount(), before.triangleCount() + 1);
  EXPECT_EQ(entries().size(), 1u);  // replaced, not added to
}

// A .gltf's external buffer is an input too: new bytes there mean a new load.
TEST_F(MeshCacheTest, GltfExternalBufferChangeIsNoticed) {
  const auto writeBin = [&](float x) {
    const float p[9] = {0, 0, 0, x, 0, 0, 0, 1, 0};
    write("tri.bin", std::string(reinterpret_cast<const char*>(p), sizeof p));
  };
  writeBin(1.0f);
  const fs::path gltf =
      write("tri.gltf",
            R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
            R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
            R"("buffers":[{"uri":"tri.bin","byteLength":36}],)"
            R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36}],)"
            R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3",)"
            R"("min":[0,0,0],"max":[2,1,0]}]})");
  const Scene first = loadMeshFile(gltf);
  ASSERT_EQ(entries().size(), 1u);
  expectIdentical(first, loadMeshFile(gltf));
  writeBin(2.0f);
  const Scene second = loadMeshFile(gltf);
  ASSERT_EQ(second.meshes.size(), 1u);
  ASSERT_EQ(second.meshes[0].positions.size(), 3u);
  EXPECT_EQ(first.meshes[0].positions[1].x, 1.0f);
  EXPECT_EQ(second.meshes[0].positions[1].x, 2.0f);
}

TEST_F(MeshCacheTest, NoCacheWritesNothing) {
  const fs::path obj = writeQuad();
  ScopedEnv off("DEEPIMAGE_NO_CACHE", "1");
  const Scene a = loadMeshFile(obj);
  EXPECT_TRUE(entries().empty());
}

TEST_F(MeshCacheTest, BunnyWarmLoadIsIdentical) {
  const DataPaths data = DataPaths::fromEnvironment();
  if (!data.has("stanford-bunny/bunny.obj")) GTEST_SKIP() << "no stanford-bunny in the data";
  const fs::path bunny = data.require("stanford-bunny/bunny.obj");
  const Scene cold = loadMeshFile(bunny);
  ASSERT_EQ(entries().size(), 1u);
  expectIdentical(cold, loadMeshFile(bunny));
}

// The cache stores whole mip chains; fromChain must give back the texture they came from.
TEST(TextureFromChain, MatchesTheBuiltChainAndRejectsWrongCounts) {
  std::vector<uint8_t> rgba(5 * 3 * 4);
  for (size_t i = 0; i < rgba.size(); ++i) rgba[i] = uint8_t(i * 29 + 3);
  const Texture built("t", 5, 3, rgba);
  const Texture again = Texture::fromChain("t", 5, 3, built.texels());
  EXPECT_EQ(again.texels(), built.texels());
  EXPECT_EQ(again.hasAlpha(), built.hasAlpha());
  ASSERT_EQ(again.levels().size(), built.levels().size());
  for (size_t l = 0; l < built.levels().size(); ++l) {
    EXPECT_EQ(again.levels()[l].width, built.levels()[l].width);
    EXPECT_EQ(again.levels()[l].height, built.levels()[l].height);
    EXPECT_EQ(again.levels()[l].offset, built.levels()[l].offset);
    EXPECT_TRUE(std::equal(again.levels()[l].rgba.begin(), again.levels()[l].rgba.end(),
                           built.levels()[l].rgba.begin(), built.levels()[l].rgba.end()));
  }
  EXPECT_EQ(again.sample({0.3f, 0.7f}, 0.6f), built.sample({0.3f, 0.7f}, 0.6f));
  std::vector<uint32_t> shorter = built.texels();
  shorter.pop_back();
  EXPECT_THROW(Texture::fromChain("t", 5, 3, shorter), Error);
  std::vector<uint32_t> longer = built.texels();
  longer.push_back(0);
  EXPECT_THROW(Texture::fromChain("t", 5, 3, longer), Error);
  EXPECT_THROW(Texture::fromChain("t", 0, 3, {}), Error);
}

TEST_F(MeshCacheTest, CliClearsTheCache) {
  const fs::path obj = writeQuad();
  loadMeshFile(obj);
  ASSERT_EQ(entries().size(), 1u);
  const std::string cmd =
      std::string(DEEPIMAGE_CLI) + " cache --clear > " + (mDir / "out.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(entries().empty());
  EXPECT_NE(read(mDir / "out.txt").find("1 entries"), std::string::npos) << read(mDir / "out.txt");
  EXPECT_TRUE(fs::exists(mDir / "cache"));  // only meshes/ goes: downloads stay
}

}  // namespace
}  // namespace deepimage
