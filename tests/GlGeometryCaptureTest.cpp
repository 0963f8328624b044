// The GL geometry capture (issue 18): every layout keeps each fragment's eye-space normal
// beside it, and the deep image read back with its normals is the CPU's to the bit (fragments
// and octahedral normals), perspective and orthographic; with geometry off nothing changes.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "CliRunner.h"
#include "GlTestSupport.h"
#include "TestScenes.h"
#include "deepimage/SceneLibrary.h"
#include "sampling/GeometryCapture.h"

namespace deepimage {
namespace {

GlRenderOptions glOptions(LfbLayout layout, int w, int h) {
  GlRenderOptions o;
  o.width = w;
  o.height = h;
  o.layout = layout;
  o.lfb.bruteForceLayers = 64;
  o.lfb.predictedFragments = 64;  // linked lists and pages render again, geometry and all
  o.captureGeometry = true;
  return o;
}

TEST(GlGeometryCapture, EveryLayoutGivesTheCpusFragmentsAndNormals) {
  GlRenderer& gl = test::sharedGlRenderer();
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  for (Projection projection : {Projection::Perspective, Projection::Orthographic}) {
    View view = scene.views.front();
    view.camera.projection = projection;
    view.camera.orthoHeight = 3.2f;
    RasterOptions raster;
    raster.width = 64;
    raster.height = 48;
    const sampling::GeometricCapture cpu =
        sampling::captureGeometry(scene, view, LfbLayout::Linearized, raster);
    ASSERT_GT(cpu.image.fragmentCount(), 1000u);
    for (LfbLayout layout : kAllLfbLayouts) {
      const GlRenderOptions o = glOptions(layout, raster.width, raster.height);
      const GlFrame frame = gl.capture(scene, view, o);
      std::vector<uint32_t> normals;
      DeepImage got = gl.readDeepImage(o, frame, normals);
      ASSERT_EQ(normals.size(), got.fragmentCount()) << toString(layout);
      sampling::sortWithGeometry(got, normals);
      ASSERT_EQ(got.offsets(), cpu.image.offsets()) << toString(layout);
      uint64_t fragmentsOff = 0, normalsOff = 0;
      for (uint64_t i = 0; i < got.fragmentCount(); ++i) {
        fragmentsOff += got.fragments()[i].key() != cpu.image.fragments()[i].key();
        normalsOff += normals[i] != cpu.geometry[i].normal;
      }
      EXPECT_EQ(fragmentsOff, 0u) << toString(layout) << " projection " << int(projection);
      EXPECT_EQ(normalsOff, 0u) << toString(layout) << " projection " << int(projection) << " of "
                                << got.fragmentCount();
    }
  }
}

TEST(GlGeometryCapture, WithoutGeometryNoNormalsComeBack) {
  GlRenderer& gl = test::sharedGlRenderer();
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  GlRenderOptions o = glOptions(LfbLayout::Linearized, 32, 24);
  o.captureGeometry = false;
  const GlFrame frame = gl.capture(scene, scene.views.front(), o);
  std::vector<uint32_t> normals{1, 2, 3};
  const DeepImage image = gl.readDeepImage(o, frame, normals);
  EXPECT_GT(image.fragmentCount(), 0u);
  EXPECT_TRUE(normals.empty());
}

std::string bytesOf(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `render --backend gl --deep-out` writes the normals and the camera: the CPU's file to the
// byte, which `reproject` reads as geometry.
TEST(GlGeometryCapture, TheCliWritesTheCpusDeepFileWithNormals) {
  const std::filesystem::path dir = test::freshCliDir("GlGeometryCapture", "cli");
  const std::string gl = (dir / "gl.exr").string(), cpu = (dir / "cpu.exr").string();
  auto r = test::runCli("render --backend gl --scene tori --size 48x40 -q -o " +
                        (dir / "gl.png").string() + " --deep-out " + gl);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = test::runCli("render --scene tori --size 48x40 -q -o " + (dir / "cpu.png").string() +
                   " --deep-out " + cpu);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string glBytes = bytesOf(gl);
  EXPECT_GT(glBytes.size(), 1000u);
  EXPECT_TRUE(glBytes == bytesOf(cpu)) << "the GL and CPU deep files differ";
  r = test::runCli("reproject " + gl + " -q -o " + (dir / "orbit.png").string() + " --orbit 20,10");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "orbit.png"));
}

}  // namespace
}  // namespace deepimage
