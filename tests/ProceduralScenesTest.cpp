// The scene library: every procedural scene builds, deterministically, with valid meshes,
// transparent materials and the thesis's named views framing it; the thesis's counts hold
// (power plant over 1M triangles, 13,468 smoke polygons, 128 planes, peak depth complexity of
// smoke and power plant V1 measured with the rasterizer); the real-mesh scenes build when their
// data is present and fail with a FileError when it is not.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include "deepimage/CaptureSink.h"
#include "deepimage/Error.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/SceneLibrary.h"
#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/Random.h"

namespace deepimage {
namespace {

const std::vector<std::string> kProceduralScenes = {"grids", "planes",     "tori", "hairball",
                                                    "smoke", "powerplant", "ship"};

// Building the large scenes takes a fraction of a second; build each once for the whole binary.
const Scene& libraryScene(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Scene>> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    auto scene = std::make_unique<Scene>(makeLibraryScene(name, DataPaths::fromEnvironment()));
    it = cache.emplace(name, std::move(scene)).first;
  }
  return *it->second;
}

const SceneInfo& infoFor(const std::string& name) {
  for (const SceneInfo& info : sceneLibrary())
    if (info.name == name) return info;
  throw std::runtime_error("not in the library: " + name);
}

void expectValidMeshes(const Scene& scene) {
  ASSERT_FALSE(scene.meshes.empty());
  ASSERT_FALSE(scene.instances.empty());
  for (const Mesh& mesh : scene.meshes) {
    SCOPED_TRACE(mesh.name);
    EXPECT_EQ(mesh.indices.size() % 3, 0u);
    EXPECT_LT(mesh.material, scene.materials.size());
    const size_t n = mesh.positions.size();
    for (uint32_t index : mesh.indices) ASSERT_LT(index, n);
    for (const glm::vec3& p : mesh.positions)
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    if (!mesh.normals.empty()) {
      ASSERT_EQ(mesh.normals.size(), n);
      for (const glm::vec3& normal : mesh.normals) ASSERT_NEAR(glm::length(normal), 1.0f, 1e-3f);
    }
    if (!mesh.uvs.empty()) {
      EXPECT_EQ(mesh.uvs.size(), n);
    }
  }
  for (const Instance& instance : scene.instances) {
    ASSERT_LT(instance.mesh, scene.meshes.size());
    if (instance.material) {
      EXPECT_LT(*instance.material, scene.materials.size());
    }
  }
  for (const Material& material : scene.materials) {
    if (material.diffuseTexture >= 0) {
      EXPECT_LT(static_cast<size_t>(material.diffuseTexture), scene.textures.size());
    }
  }
}

// The thesis renders every scene with transparency.
void expectTransparent(const Scene& scene) {
  for (const Material& material : scene.materials) {
    SCOPED_TRACE(material.name);
    const float alpha = material.baseColor.a * material.opacity;
    EXPECT_GT(alpha, 0.0f);
    EXPECT_LT(alpha, 1.0f);
  }
}

// A share of the scene's vertices (sampled over instances) inside the view's clip volume.
double visibleShare(const Scene& scene, const View& view, float aspect) {
  const glm::mat4 viewProj = view.camera.projectionMatrix(aspect) * view.camera.viewMatrix();
  size_t inside = 0, total = 0;
  for (const Instance& instance : scene.instances) {
    const Mesh& mesh = scene.meshes[instance.mesh];
    const glm::mat4 m = viewProj * instance.transform;
    const size_t step = std::max<size_t>(1, mesh.positions.size() / 2000);
    for (size_t i = 0; i < mesh.positions.size(); i += step) {
      const glm::vec4 c = m * glm::vec4(mesh.positions[i], 1.0f);
      ++total;
      if (c.w > 0.0f && std::fabs(c.x) <= c.w && std::fabs(c.y) <= c.w && std::fabs(c.z) <= c.w)
        ++inside;
    }
  }
  return total ? static_cast<double>(inside) / static_cast<double>(total) : 0.0;
}

void expectViewsFrameScene(const Scene& scene, const std::vector<std::string>& names) {
  ASSERT_EQ(scene.views.size(), names.size());
  for (size_t i = 0; i < names.size(); ++i) EXPECT_EQ(scene.views[i].name, names[i]);
  const float aspect = static_cast<float>(scene.defaultWidth) / scene.defaultHeight;
  const auto [lo, hi] = scene.bounds();
  const glm::vec3 centre = 0.5f * (lo + hi);
  for (const View& view : scene.views) {
    SCOPED_TRACE(view.name);
    const Camera& camera = view.camera;
    EXPECT_GT(camera.nearPlane, 0.0f);
    EXPECT_GT(camera.farPlane, camera.nearPlane);
    // Near not absurdly small: depth precision stays usable.
    EXPECT_GT(camera.nearPlane / camera.farPlane, 1e-4f);
    EXPECT_GT(glm::length(camera.target - camera.eye), 0.0f);
    // The view looks at the scene: its bounds centre is in front of the camera and a good
    // share of the geometry is inside the frustum.
    const glm::vec3 forward = glm::normalize(camera.target - camera.eye);
    EXPECT_GT(glm::dot(centre - camera.eye, forward), 0.0f);
    EXPECT_GT(visibleShare(scene, view, aspect), 0.1);
    // Nothing lies beyond the far plane.
    for (int corner = 0; corner < 8; ++corner) {
      const glm::vec3 c((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y,
                        (corner & 4) ? hi.z : lo.z);
      EXPECT_LE(glm::dot(c - camera.eye, forward), camera.farPlane);
    }
  }
}

TEST(SceneLibrary, ListsTheThesisScenes) {
  std::set<std::string> names;
  for (const SceneInfo& info : sceneLibrary()) {
    EXPECT_TRUE(names.insert(info.name).second) << "duplicate " << info.name;
    EXPECT_FALSE(info.description.empty());
    EXPECT_FALSE(info.views.empty());
    EXPECT_TRUE(isLibraryScene(info.name));
  }
  for (const char* name : {"grids", "planes", "tori", "hairball", "smoke", "powerplant", "ship",
                           "fence", "atrium", "dragon", "bunny"})
    EXPECT_TRUE(names.count(name)) << name;
  for (const std::string& name : kProceduralScenes) EXPECT_FALSE(infoFor(name).needsData);
  for (const char* name : {"fence", "atrium", "dragon", "bunny"})
    EXPECT_TRUE(infoFor(name).needsData) << name;
  EXPECT_EQ(infoFor("planes").views, (std::vector<std::string>{"fwd", "rev"}));
  EXPECT_EQ(infoFor("hairball").views, (std::vector<std::string>{"fwd", "rev"}));
  EXPECT_EQ(infoFor("powerplant").views, (std::vector<std::string>{"v1", "v2", "v3"}));
  EXPECT_EQ(infoFor("atrium").views, (std::vector<std::string>{"v1", "v2"}));
}

TEST(SceneLibrary, UnknownNameIsAnErrorListingTheScenes) {
  EXPECT_FALSE(isLibraryScene("no-such-scene"));
  try {
    makeLibraryScene("no-such-scene", DataPaths::fromEnvironment());
    FAIL() << "expected an Error";
  } catch (const FileError&) {
    FAIL() << "an unknown name is not a file problem";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("no-such-scene"), std::string::npos) << message;
    for (const SceneInfo& info : sceneLibrary())
      EXPECT_NE(message.find(info.name), std::string::npos) << message;
  }
}

class ProceduralScene : public testing::TestWithParam<std::string> {};

TEST_P(ProceduralScene, BuildsWithValidMeshesAndItsViews) {
  const Scene& scene = libraryScene(GetParam());
  EXPECT_EQ(scene.name, GetParam());
  EXPECT_EQ(scene.defaultWidth, 1920);
  EXPECT_EQ(scene.defaultHeight, 1080);
  EXPECT_EQ(scene.background.a, 1.0f);
  EXPECT_GT(glm::length(scene.light.direction), 0.0f);
  expectValidMeshes(scene);
  expectTransparent(scene);
  expectViewsFrameScene(scene, infoFor(GetParam()).views);
  for (const Texture& texture : scene.textures) {
    EXPECT_GT(texture.width(), 0);
    EXPECT_GT(texture.height(), 0);
  }
}

TEST_P(ProceduralScene, IsDeterministic) {
  const Scene& first = libraryScene(GetParam());
  const Scene second = makeLibraryScene(GetParam(), DataPaths::fromEnvironment());
  ASSERT_EQ(first.meshes.size(), second.meshes.size());
  for (size_t m = 0; m < first.meshes.size(); ++m) {
    EXPECT_TRUE(first.meshes[m].positions == second.meshes[m].positions) << "mesh " << m;
    EXPECT_TRUE(first.meshes[m].indices == second.meshes[m].indices) << "mesh " << m;
    EXPECT_TRUE(first.meshes[m].uvs == second.meshes[m].uvs) << "mesh " << m;
  }
  ASSERT_EQ(first.instances.size(), second.instances.size());
  for (size_t i = 0; i < first.instances.size(); ++i) {
    EXPECT_TRUE(first.instances[i].transform == second.instances[i].transform) << i;
    EXPECT_EQ(first.instances[i].material, second.instances[i].material) << i;
  }
  ASSERT_EQ(first.views.size(), second.views.size());
  for (size_t v = 0; v < first.views.size(); ++v) {
    EXPECT_EQ(first.views[v].camera.eye, second.views[v].camera.eye);
    EXPECT_EQ(first.views[v].camera.farPlane, second.views[v].camera.farPlane);
  }
}

INSTANTIATE_TEST_SUITE_P(Library, ProceduralScene, testing::ValuesIn(kProceduralScenes),
                         [](const testing::TestParamInfo<std::string>& param) {
                           return param.param;
                         });

TEST(ProceduralScenes, TriangleCountsFollowTheThesis) {
  EXPECT_GE(libraryScene("powerplant").triangleCount(), 1'000'000u);
  EXPECT_EQ(libraryScene("smoke").triangleCount(), 13'468u);  // 6,734 quads
  EXPECT_EQ(libraryScene("grids").triangleCount(), 10u * 20'000u);
  EXPECT_EQ(libraryScene("planes").instances.size(), 128u);
  EXPECT_EQ(libraryScene("planes").triangleCount(), 256u);
  EXPECT_GT(libraryScene("tori").triangleCount(), 10'000u);
  EXPECT_GT(libraryScene("hairball").triangleCount(), 100'000u);
  EXPECT_LE(libraryScene("hairball").triangleCount(), 2'000'000u);
}

// Grids share their edges: each layer's vertices form one lattice, not separate quads.
TEST(ProceduralScenes, GridLayersShareVertices) {
  for (const Mesh& mesh : libraryScene("grids").meshes) {
    EXPECT_EQ(mesh.triangleCount(), 20'000u);
    EXPECT_EQ(mesh.positions.size(), 101u * 101u);
  }
}

// View "fwd" sees the planes in submission order, front to back; "rev" the reverse.
TEST(ProceduralScenes, PlanesAreSortedForTheForwardView) {
  const Scene& scene = libraryScene("planes");
  for (const char* name : {"fwd", "rev"}) {
    const View* view = scene.findView(name);
    ASSERT_NE(view, nullptr);
    const glm::vec3 forward = glm::normalize(view->camera.target - view->camera.eye);
    const bool ascending = std::string(name) == "fwd";
    float previous = ascending ? -1e30f : 1e30f;
    for (const Instance& instance : scene.instances) {
      const float depth = glm::dot(glm::vec3(instance.transform[3]) - view->camera.eye, forward);
      EXPECT_TRUE(ascending ? depth > previous : depth < previous) << name;
      previous = depth;
    }
  }
}

// The hairball's strands are stored front to back for view "fwd" (nearest first).
TEST(ProceduralScenes, HairballIsStoredInDepthOrder) {
  const Scene& scene = libraryScene("hairball");
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& mesh = scene.meshes[0];
  const glm::vec3 eye = scene.findView("fwd")->camera.eye;
  const size_t tenth = mesh.positions.size() / 10;
  double first = 0.0, last = 0.0;
  for (size_t i = 0; i < tenth; ++i) {
    first += glm::distance(mesh.positions[i], eye);
    last += glm::distance(mesh.positions[mesh.positions.size() - 1 - i], eye);
  }
  EXPECT_LT(first, last);
}

// Smoke billboards all face the default camera.
TEST(ProceduralScenes, SmokeQuadsFaceTheCamera) {
  const Scene& scene = libraryScene("smoke");
  const Camera& camera = scene.views.front().camera;
  const glm::vec3 forward = glm::normalize(camera.target - camera.eye);
  for (const Mesh& mesh : scene.meshes) {
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
      const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
      const glm::vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
      const glm::vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
      const glm::vec3 normal = glm::normalize(glm::cross(b - a, c - a));
      ASSERT_GT(std::fabs(glm::dot(normal, forward)), 0.999f);
    }
  }
}

TEST(ProceduralScenes, PowerPlantUsesInstancing) {
  const Scene& scene = libraryScene("powerplant");
  EXPECT_GT(scene.instances.size(), scene.meshes.size() * 10);
}

// Counts every fragment a pixel receives: its depth complexity (no culling, nothing rejected).
class DepthComplexitySink : public CaptureSink {
 public:
  bool passCountsOnly(int /*pass*/) const override { return true; }
  void beginPass(int /*pass*/, int width, int height) override {
    mCounts = std::vector<std::atomic<uint32_t>>(static_cast<size_t>(width) * height);
  }
  void capture(int /*pass*/, std::span<const PixelFragment> batch) override {
    for (const PixelFragment& f : batch) mCounts[f.pixel].fetch_add(1, std::memory_order_relaxed);
  }
  uint32_t peak() const {
    uint32_t peak = 0;
    for (const auto& c : mCounts) peak = std::max(peak, c.load(std::memory_order_relaxed));
    return peak;
  }
  uint64_t total() const {
    uint64_t total = 0;
    for (const auto& c : mCounts) total += c.load(std::memory_order_relaxed);
    return total;
  }

 private:
  std::vector<std::atomic<uint32_t>> mCounts;
};

DepthComplexitySink measure(const Scene& scene, const std::string& viewName) {
  const View* view = scene.findView(viewName);
  if (view == nullptr) throw std::runtime_error("no view " + viewName);
  RasterOptions options;
  options.width = scene.defaultWidth;
  options.height = scene.defaultHeight;
  options.shading = Shading::Unlit;
  DepthComplexitySink sink;
  rasterize(scene, *view, options, sink);
  return sink;
}

// The thesis's smoke peaks at 136 fragments a pixel, its power plant V1 at 424 (Table 4.2,
// 5.2); the briefs for these stand-ins ask for above 100 and above 250 at 1920x1080.
TEST(ProceduralScenes, SmokeIsDeep) {
  const DepthComplexitySink sink = measure(libraryScene("smoke"), "default");
  EXPECT_GT(sink.peak(), 100u);
  EXPECT_GT(sink.total(), 5'000'000u);
}

// Fig 7.18(c): glass walls (inner and outer, front and back) around a ship whose rigging and
// sails are thin; side on, a ray through the masts meets at least six surfaces.
TEST(ProceduralScenes, ShipInBottleRendersThinPartsBehindGlass) {
  const Scene& scene = libraryScene("ship");
  std::set<std::string> meshes;
  for (const Mesh& mesh : scene.meshes) meshes.insert(mesh.name);
  for (const char* name : {"bottle", "hull", "spars", "sails"}) EXPECT_TRUE(meshes.count(name));
  for (const Material& m : scene.materials) {
    if (m.name == "glass") {
      EXPECT_LT(m.opacity, 0.5f);
    }
  }
  RasterOptions options;
  options.width = 480;
  options.height = 270;
  options.shading = Shading::Unlit;
  DepthComplexitySink sink;
  rasterize(scene, *scene.findView("side"), options, sink);
  EXPECT_GE(sink.peak(), 6u);
  EXPECT_GT(sink.total(), 4u * 480u * 100u);  // the bottle fills most of the frame, 4 walls deep
}

TEST(ProceduralScenes, PowerPlantViewOneIsVeryDeep) {
  const DepthComplexitySink sink = measure(libraryScene("powerplant"), "v1");
  EXPECT_GT(sink.peak(), 250u);
}

TEST(ProceduralScenes, PlanesPeakAtTheirCount) {
  const Scene& scene = libraryScene("planes");
  for (const char* view : {"fwd", "rev"}) {
    const DepthComplexitySink sink = measure(scene, view);
    EXPECT_EQ(sink.peak(), 128u) << view;
    EXPECT_NEAR(static_cast<double>(sink.total()), 40e6, 4e6) << view;
  }
}

struct RealScene {
  const char* name;
  const char* file;
};
// Names the parameter in test listings (ctest's names), not as "16-byte object <...>".
void PrintTo(const RealScene& s, std::ostream* os) {
  *os << s.name << " (" << s.file << ")";
}

class RealMeshScene : public testing::TestWithParam<RealScene> {};

TEST_P(RealMeshScene, BuildsWhenItsDataIsPresent) {
  const DataPaths data = DataPaths::fromEnvironment();
  if (!data.has(GetParam().file))
    GTEST_SKIP() << GetParam().file << " is not in the data directory or cache (" << data.data
                 << ", " << data.cache
                 << "); set DEEPIMAGE_DATA, or run scripts/install-deps.sh for the dragon";
  const Scene scene = makeLibraryScene(GetParam().name, data);
  EXPECT_EQ(scene.name, GetParam().name);
  expectValidMeshes(scene);
  expectTransparent(scene);
  expectViewsFrameScene(scene, infoFor(GetParam().name).views);
}

TEST_P(RealMeshScene, MissingDataIsAFileError) {
  DataPaths nowhere;
  nowhere.data = testing::TempDir() + "/deepimage-no-data";
  nowhere.cache = testing::TempDir() + "/deepimage-no-cache";
  EXPECT_THROW(makeLibraryScene(GetParam().name, nowhere), FileError);
}

INSTANTIATE_TEST_SUITE_P(Library, RealMeshScene,
                         testing::Values(RealScene{"fence", "stanford-dragon/dragon_vrip.ply"},
                                         RealScene{"dragon", "stanford-dragon/dragon_vrip.ply"},
                                         RealScene{"bunny", "stanford-bunny/bunny.obj"},
                                         RealScene{"atrium", "crytek-sponza-partial/sponza.obj"}),
                         [](const testing::TestParamInfo<RealScene>& param) {
                           return std::string(param.param.name);
                         });

// The shared building blocks.
TEST(MeshBuilder, BoxHasOutwardUnitNormals) {
  procedural::MeshBuilder builder("box", 0);
  builder.addBox(glm::vec3(-1.0f, -2.0f, -3.0f), glm::vec3(1.0f, 2.0f, 3.0f));
  const Mesh& mesh = builder.mesh();
  ASSERT_EQ(mesh.triangleCount(), 12u);
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
    const glm::vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
    const glm::vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
    const glm::vec3 centroid = (a + b + c) / 3.0f;
    const glm::vec3 winding = glm::cross(b - a, c - a);
    // Counter-clockwise seen from outside, and the stored normal agrees.
    EXPECT_GT(glm::dot(winding, centroid), 0.0f);
    EXPECT_GT(glm::dot(mesh.normals[mesh.indices[3 * t]], centroid), 0.0f);
  }
}

TEST(MeshBuilder, TubeFollowsItsPathAtItsRadius) {
  const std::vector<glm::vec3> corners = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {4, 4, 4}};
  const std::vector<glm::vec3> path = procedural::roundCorners(corners, 1.0f);
  EXPECT_EQ(path.front(), corners.front());
  EXPECT_EQ(path.back(), corners.back());
  EXPECT_GT(path.size(), corners.size());
  procedural::MeshBuilder builder("tube", 0);
  builder.addTube(path, 0.25f, 8, true);
  const Mesh& mesh = builder.mesh();
  // Every side vertex is a radius away from the path (the arcs are finely sampled).
  for (size_t i = 0; i < path.size() * 9; ++i) {
    float nearest = 1e9f;
    for (size_t k = 0; k + 1 < path.size(); ++k) {
      const glm::vec3 d = path[k + 1] - path[k];
      const float s =
          glm::clamp(glm::dot(mesh.positions[i] - path[k], d) / glm::dot(d, d), 0.0f, 1.0f);
      nearest = std::min(nearest, glm::distance(mesh.positions[i], path[k] + s * d));
    }
    EXPECT_NEAR(nearest, 0.25f, 0.03f) << i;
  }
}

TEST(MeshBuilder, OrthonormalBasisIsRightHanded) {
  procedural::Random rng(7);
  for (int i = 0; i < 1000; ++i) {
    const glm::vec3 n = rng.unitVector();
    glm::vec3 t, b;
    procedural::orthonormalBasis(n, t, b);
    EXPECT_NEAR(glm::dot(t, n), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(b, n), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(t, b), 0.0f, 1e-5f);
    EXPECT_NEAR(glm::distance(glm::cross(t, b), n), 0.0f, 1e-4f);
  }
}

TEST(Random, IsReproducibleAndInRange) {
  procedural::Random a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 10000; ++i) {
    const float u = a.uniform();
    EXPECT_EQ(u, b.uniform());
    differs |= u != c.uniform();
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    const int k = a.uniformInt(-3, 5);
    b.uniformInt(-3, 5);
    c.uniformInt(-3, 5);
    ASSERT_GE(k, -3);
    ASSERT_LE(k, 5);
  }
  EXPECT_TRUE(differs);
  // A known value pins the generator: scenes must not change when the code is refactored.
  EXPECT_EQ(procedural::Random(0).nextU64(), 0xE220A8397B1DCDAFull);
}

}  // namespace
}  // namespace deepimage
