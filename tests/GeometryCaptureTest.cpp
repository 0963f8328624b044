// Geometry capture (thesis 7.2): every LFB layout keeps each fragment's eye-space normal beside
// it, the fragments are those of a capture without geometry, the normals are the surface's
// (orthographic and perspective, any camera orientation), and the SIMD and scalar shading paths
// give the same bits.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "TestScenes.h"
#include "deepimage/Error.h"
#include "deepimage/Lfb.h"
#include "deepimage/Octahedral.h"
#include "deepimage/SceneLibrary.h"
#include "sampling/GeometryCapture.h"

namespace deepimage::sampling {
namespace {

RasterOptions rasterAt(int w, int h) {
  RasterOptions o;
  o.width = w;
  o.height = h;
  o.threads = 2;
  return o;
}

TEST(GeometryCapture, EveryLayoutGivesTheSameFragmentsAndNormals) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const View& view = scene.views.front();
  const RasterOptions raster = rasterAt(96, 64);
  // The fragments a capture without geometry gives, sorted.
  const std::unique_ptr<Lfb> plain = makeLfb(LfbLayout::Linearized);
  captureLfb(*plain, scene, view, raster);
  DeepImage want = plain->toDeepImage();
  want.sortPixels();
  ASSERT_GT(want.fragmentCount(), 3000u);

  const GeometricCapture first = captureGeometry(scene, view, LfbLayout::Linearized, raster);
  ASSERT_EQ(first.geometry.size(), want.fragmentCount());
  EXPECT_EQ(first.image.offsets(), want.offsets());
  for (uint64_t i = 0; i < want.fragmentCount(); ++i)
    ASSERT_EQ(first.image.fragments()[i].key(), want.fragments()[i].key()) << i;
  // Normals vary over the tori (not one constant written everywhere).
  size_t differ = 0;
  for (size_t i = 1; i < first.geometry.size(); ++i)
    differ += first.geometry[i].normal != first.geometry[i - 1].normal;
  EXPECT_GT(differ, first.geometry.size() / 2);

  LfbOptions small;
  small.predictedFragments = 64;  // linked lists and pages re-render with geometry on too
  for (LfbLayout layout : kAllLfbLayouts) {
    LfbOptions o = small;
    o.bruteForceLayers = 64;
    const GeometricCapture c = captureGeometry(scene, view, layout, raster, o);
    ASSERT_EQ(c.image.offsets(), first.image.offsets()) << toString(layout);
    for (uint64_t i = 0; i < want.fragmentCount(); ++i) {
      ASSERT_EQ(c.image.fragments()[i].key(), first.image.fragments()[i].key()) << toString(layout);
      ASSERT_EQ(c.geometry[i].normal, first.geometry[i].normal) << toString(layout) << " " << i;
    }
  }
}

TEST(GeometryCapture, BruteForceKeepsEachNearestFragmentsOwnNormal) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const RasterOptions raster = rasterAt(64, 48);
  const GeometricCapture all =
      captureGeometry(scene, scene.views.front(), LfbLayout::Linearized, raster);
  LfbOptions o;
  o.bruteForceLayers = 2;
  const GeometricCapture bf =
      captureGeometry(scene, scene.views.front(), LfbLayout::BruteForce, raster, o);
  uint64_t truncated = 0;
  for (size_t p = 0; p < all.image.pixelCount(); ++p) {
    const uint64_t a = all.image.offsets()[p], b = bf.image.offsets()[p];
    ASSERT_EQ(bf.image.count(p), std::min(all.image.count(p), 2u));
    truncated += all.image.count(p) > 2;
    for (uint32_t k = 0; k < bf.image.count(p); ++k) {
      ASSERT_EQ(bf.image.fragments()[b + k].key(), all.image.fragments()[a + k].key());
      ASSERT_EQ(bf.geometry[b + k].normal, all.geometry[a + k].normal) << p;
    }
  }
  EXPECT_GT(truncated, 100u);  // the replacement path ran
}

// A square facing +z with vertex normal n everywhere, seen by camera: every fragment's normal
// is the eye-space n.
void expectNormalEverywhere(const Camera& camera, glm::vec3 worldNormal, bool simd) {
  Scene scene =
      test::triangleScene({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, {0, 1, 2, 0, 2, 3});
  scene.meshes[0].normals.assign(4, worldNormal);
  RasterOptions raster = rasterAt(40, 30);
  raster.simdShading = simd;
  const GeometricCapture c =
      captureGeometry(scene, View{"test", camera}, LfbLayout::LinkedLists, raster);
  ASSERT_GT(c.geometry.size(), 100u);
  const glm::vec3 want = glm::normalize(glm::mat3(camera.viewMatrix()) * worldNormal);
  for (const FragmentGeometry& g : c.geometry) {
    const glm::vec3 got = decodeOctahedral(g.normal);
    ASSERT_NEAR(got.x, want.x, 1e-4f);
    ASSERT_NEAR(got.y, want.y, 1e-4f);
    ASSERT_NEAR(got.z, want.z, 1e-4f);
  }
  EXPECT_EQ(c.camera.projection, camera.projection);
  EXPECT_EQ(c.camera.width, 40);
}

TEST(GeometryCapture, NormalsAreInTheCapturesEyeSpace) {
  Camera ortho;
  ortho.projection = Projection::Orthographic;
  ortho.eye = {1.5f, 1.0f, 4.0f};
  ortho.target = {0, 0, 0};
  ortho.orthoHeight = 3.0f;
  Camera persp;
  persp.eye = {-2.0f, 0.5f, 3.0f};
  persp.target = {0, 0, 0};
  persp.fovYDegrees = 50.0f;
  for (bool simd : {true, false}) {
    expectNormalEverywhere(ortho, glm::normalize(glm::vec3(0.3f, -0.2f, 1.0f)), simd);
    expectNormalEverywhere(persp, glm::normalize(glm::vec3(-0.5f, 0.4f, 0.7f)), simd);
  }
}

TEST(GeometryCapture, SimdAndScalarShadingGiveTheSameNormals) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  RasterOptions raster = rasterAt(80, 60);
  const GeometricCapture simd =
      captureGeometry(scene, scene.views.front(), LfbLayout::Coalesced, raster);
  raster.simdShading = false;
  raster.threads = 1;
  const GeometricCapture scalar =
      captureGeometry(scene, scene.views.front(), LfbLayout::Coalesced, raster);
  ASSERT_EQ(simd.geometry.size(), scalar.geometry.size());
  for (size_t i = 0; i < simd.geometry.size(); ++i)
    ASSERT_EQ(simd.geometry[i].normal, scalar.geometry[i].normal) << i;
}

TEST(GeometryCapture, AnLfbWithoutGeometryRefusesToGiveNormals) {
  const std::unique_ptr<Lfb> lfb = makeLfb(LfbLayout::Linearized);
  std::vector<uint32_t> normals;
  EXPECT_THROW(lfb->toDeepImage(normals), Error);
  EXPECT_FALSE(lfb->capturesGeometry());
}

TEST(GeometryCapture, TheNormalsMemoryIsCountedOnlyWhenOn) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  for (LfbLayout layout : kAllLfbLayouts) {
    for (bool on : {false, true}) {
      const std::unique_ptr<Lfb> lfb = makeLfb(layout);
      lfb->setGeometryCapture(on);
      const LfbStats stats = captureLfb(*lfb, scene, scene.views.front(), rasterAt(32, 24));
      bool listed = false;
      for (const MemoryPart& m : stats.memory)
        if (m.part == "normals") listed = m.bytes >= 4 * stats.fragments;
      EXPECT_EQ(listed, on) << toString(layout);
    }
  }
}

}  // namespace
}  // namespace deepimage::sampling
