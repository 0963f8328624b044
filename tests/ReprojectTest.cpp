// Reprojection of real captures (thesis 7.5): a geometry capture of the tori raycast from its
// own camera gives back the resolved image on the pixels whose fragments connect, orthographic
// and perspective; `deepimage reproject` does the same from a deep file, and refuses files
// without geometry and degenerate views with exit 2, writing nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>

#include "CliRunner.h"
#include "deepimage/Composite.h"
#include "deepimage/DeepExr.h"
#include "deepimage/ImageIO.h"
#include "deepimage/SceneLibrary.h"
#include "sampling/DeepRaycast.h"
#include "sampling/GeometryCapture.h"

namespace deepimage::sampling {
namespace {

namespace fs = std::filesystem;

struct Match {
  uint64_t compared = 0, within = 0;
  double share() const { return compared ? double(within) / double(compared) : 0.0; }
};

// Pixels covered in the capture and not lost: within 2/255 in every channel.
Match matchConnected(const Image& got, const Image& want, const std::vector<uint8_t>& lost,
                     const DeepImage& capture) {
  Match m;
  for (int y = 0; y < want.height; ++y)
    for (int x = 0; x < want.width; ++x) {
      const size_t p = size_t(y) * size_t(want.width) + size_t(x);
      if (capture.count(p) == 0 || lost[p]) continue;
      ++m.compared;
      const glm::vec4 d = glm::abs(got.at(x, y) - want.at(x, y));
      const bool ok = std::max(std::max(d.r, d.g), std::max(d.b, d.a)) <= 2.0f / 255.0f;
      m.within += ok;
    }
  return m;
}

TEST(Reproject, TheCaptureCameraGivesBackTheResolvedToriOnConnectedPixels) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
    View view = scene.views.front();
    view.camera.projection = projection;
    view.camera.orthoHeight = 3.2f;
    RasterOptions raster;
    raster.width = raster.height = 128;
    const GeometricCapture c = captureGeometry(scene, view, LfbLayout::Linearized, raster);
    Image want(raster.width, raster.height, glm::vec4(0.0f));
    for (int y = 0; y < want.height; ++y)
      for (int x = 0; x < want.width; ++x)
        want.at(x, y) = compositeOver(c.image.pixel(size_t(y) * 128 + size_t(x)), glm::vec4(0.0f));
    const DeepRaycaster raycaster(c.deep(), {});
    const Image got = raycaster.render(c.worldToCapture(), view.camera, 128, 128);
    const Match m = matchConnected(got, want, raycaster.lostPixelMask(), c.image);
    EXPECT_GT(m.compared, 4000u);
    // The target: 99% (99.4% orthographic, 99.3% perspective). Rays from the capture
    // camera run along tile walls and meet each fragment at the corner of up to four
    // primitives: walking one tile lost layers (88% and 84%), counting every corner would
    // count a layer up to four times (docs/CONNECTIVITY.md).
    EXPECT_GE(m.share(), 0.99) << m.within << " of " << m.compared;
    EXPECT_LT(raycaster.setupStats().lostPixelShare(), 0.02);
  }
}

// The CLI round trip: render -> deep EXR with normals and camera -> reproject from the capture
// camera (no view options) over the scene's background matches the render's own PNG.
TEST(Reproject, TheCliReprojectsADeepFileFromItsCaptureCamera) {
  const fs::path dir = test::freshCliDir("Reproject", "roundtrip");
  const std::string exr = (dir / "tori.exr").string(), png = (dir / "tori.png").string();
  auto r = test::runCli("render --scene tori --size 96x96 -q -o " + png + " --deep-out " + exr);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const glm::vec4 bg = scene.background;
  char background[96];
  std::snprintf(background, sizeof background, "%.9g,%.9g,%.9g,%.9g", double(bg.r), double(bg.g),
                double(bg.b), double(bg.a));
  const std::string out = (dir / "same.png").string(), json = (dir / "same.json").string();
  r = test::runCli("reproject " + exr + " -o " + out + " --json " + json + " --background " +
                   background);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + out), std::string::npos);
  const Image want = readPng(png), got = readPng(out);
  std::vector<uint32_t> normals;
  const DeepImage image = readDeepExr(exr, normals);
  uint64_t covered = 0, within = 0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 96; ++x) {
      if (image.count(size_t(y) * 96 + size_t(x)) == 0) continue;
      ++covered;
      const glm::vec4 d = glm::abs(got.at(x, y) - want.at(x, y));
      within += std::max(std::max(d.r, d.g), std::max(d.b, d.a)) <= 2.5f / 255.0f;
    }
  ASSERT_GT(covered, 2000u);
  // 99.2% of every covered pixel, lost ones included (80.9% before the corner rules).
  EXPECT_GE(double(within) / double(covered), 0.98) << within << " of " << covered;
  std::ifstream j(json);
  std::string text((std::istreambuf_iterator<char>(j)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"lost_pixel_share\""), std::string::npos);
  // The quads baseline and the other options run too.
  r = test::runCli("reproject " + exr + " -q -o " + (dir / "q.png").string() +
                   " --quads --orbit 30,15 --size 80x60 --no-space-leaping");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(readPng(dir / "q.png").width, 80);
  r = test::runCli("reproject " + exr + " -q -o " + (dir / "s.png").string() +
                   " --scene tori --view top --connect frey13");
  EXPECT_EQ(r.exitCode, 0) << r.output;
}

TEST(Reproject, RefusesFilesWithoutGeometryAndDegenerateViewsWritingNothing) {
  const fs::path dir = test::freshCliDir("Reproject", "refusals");
  const std::string exr = (dir / "tori.exr").string();
  auto r = test::runCli("render --scene tori --size 32x32 -q -o " + (dir / "t.png").string() +
                        " --deep-out " + exr);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // A deep file without geometry: the same fragments written plainly.
  const std::string plain = (dir / "plain.exr").string();
  writeDeepExr(plain, readDeepExr(exr));
  // A camera but no normals.
  std::vector<uint32_t> normals;
  DeepReadReport report;
  const DeepImage image = readDeepExr(exr, normals, &report);
  const std::string cameraOnly = (dir / "camera.exr").string();
  writeDeepExr(cameraOnly, image, DeepExrGeometry{{}, &*report.camera});
  struct Case {
    std::string args, says;
  };
  const std::vector<Case> cases = {
      {plain, plain + ": has no capture camera"},
      {cameraOnly, cameraOnly + ": has no usable normals"},
      {(dir / "missing.exr").string(), "missing.exr"},
      {exr + " --eye 0,0,0 --target 0,0,0", "degenerate view: the eye and the target"},
      {exr + " --eye 0,5,0 --target 0,0,0 --up 0,1,0", "degenerate view: the up vector"},
      {exr + " --fov 180", "degenerate view: --fov"},
      {exr + " --orbit 30", "--orbit: expected 2 numbers"},
      {exr + " --connect nearest", "unknown connect function 'nearest'"},
      {exr + " --view top", "--view names a view of --scene"},
  };
  for (const Case& c : cases) {
    const fs::path out = dir / "out.png";
    r = test::runCli("reproject " + c.args + " -o " + out.string());
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 4);
}

}  // namespace
}  // namespace deepimage::sampling
