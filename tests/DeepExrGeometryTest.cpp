// Deep EXR files of geometry captures: normals as the world-space float channels N.X, N.Y, N.Z
// and the capture camera as OpenEXR's worldToCamera and worldToNDC plus deepimage: attributes.
// A file written and read back gives the same fragments, the same octahedral normals bit for
// bit and the same camera; the standard matrices mean what OpenEXR says; files without geometry
// read as before; oiiotool reads the file and shows the attributes; `info` prints them.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "CliRunner.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "sampling/GeometryCapture.h"

namespace deepimage::sampling {
namespace {

namespace fs = std::filesystem;

GeometricCapture toriCapture(Projection projection) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  View view = scene.views.front();
  view.camera.projection = projection;
  view.camera.orthoHeight = 4.0f;
  RasterOptions raster;
  raster.width = 72;
  raster.height = 48;
  return captureGeometry(scene, view, LfbLayout::LinkedPages, raster);
}

std::vector<uint32_t> normalsOf(const GeometricCapture& c) {
  std::vector<uint32_t> n;
  for (const FragmentGeometry& g : c.geometry) n.push_back(g.normal);
  return n;
}

TEST(DeepExrGeometry, NormalsAndCameraRoundTripExactly) {
  const fs::path dir = test::freshCliDir("DeepExrGeometry", "roundtrip");
  for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
    const GeometricCapture c = toriCapture(projection);
    ASSERT_GT(c.image.fragmentCount(), 1000u);
    const std::vector<uint32_t> normals = normalsOf(c);
    const fs::path path = dir / "tori.exr";
    writeDeepExr(path, c.image, DeepExrGeometry{normals, &c.view});
    std::vector<uint32_t> read;
    DeepReadReport report;
    const DeepImage image = readDeepExr(path, read, &report);
    EXPECT_TRUE(report.normals);
    ASSERT_TRUE(report.camera);
    EXPECT_EQ(report.camera->projection, projection);
    EXPECT_EQ(report.camera->eye, c.view.eye);
    EXPECT_EQ(report.camera->target, c.view.target);
    EXPECT_EQ(report.camera->up, c.view.up);
    EXPECT_EQ(report.camera->fovYDegrees, c.view.fovYDegrees);
    EXPECT_EQ(report.camera->orthoHeight, c.view.orthoHeight);
    EXPECT_EQ(report.camera->nearPlane, c.view.nearPlane);
    EXPECT_EQ(report.camera->farPlane, c.view.farPlane);
    ASSERT_EQ(image.offsets(), c.image.offsets());
    ASSERT_EQ(read.size(), normals.size());
    size_t changed = 0;
    for (size_t i = 0; i < normals.size(); ++i) {
      ASSERT_EQ(image.fragments()[i].key(), c.image.fragments()[i].key());
      changed += read[i] != normals[i];
    }
    EXPECT_EQ(changed, 0u);
    for (const std::string& note : report.notes) EXPECT_EQ(note.find("N.X"), std::string::npos);
  }
}

TEST(DeepExrGeometry, TheStandardMatricesMeanWhatOpenExrSays) {
  const GeometricCapture c = toriCapture(Projection::Perspective);
  const fs::path path = test::freshCliDir("DeepExrGeometry", "matrices") / "tori.exr";
  writeDeepExr(path, c.image, DeepExrGeometry{{}, &c.view});  // a camera alone is allowed
  DeepReadReport report;
  std::vector<uint32_t> normals;
  readDeepExr(path, normals, &report);
  EXPECT_TRUE(normals.empty());
  EXPECT_FALSE(report.normals);
  ASSERT_TRUE(report.worldToCamera && report.worldToNdc);
  // Camera space: left-handed, +z forward, the eye at the origin.
  const glm::vec4 eye = *report.worldToCamera * glm::vec4(c.view.eye, 1.0f);
  EXPECT_NEAR(glm::length(glm::vec3(eye)), 0.0f, 1e-5f);
  const float distance = glm::length(c.view.target - c.view.eye);
  const glm::vec4 target = *report.worldToCamera * glm::vec4(c.view.target, 1.0f);
  EXPECT_NEAR(target.z, distance, 1e-4f);
  EXPECT_NEAR(target.x, 0.0f, 1e-4f);
  // NDC: the target at the centre, and up in the world is up the image (y falls).
  auto ndc = [&](glm::vec3 p) {
    const glm::vec4 q = *report.worldToNdc * glm::vec4(p, 1.0f);
    return glm::vec2(q) / q.w;
  };
  EXPECT_NEAR(ndc(c.view.target).x, 0.5f, 1e-5f);
  EXPECT_NEAR(ndc(c.view.target).y, 0.5f, 1e-5f);
  EXPECT_LT(ndc(c.view.target + 0.1f * c.view.up).y, 0.5f);
  // The top of the field of view at the target's distance is the top of the image.
  const glm::vec3 forward = glm::normalize(c.view.target - c.view.eye);
  const glm::vec3 up = glm::normalize(c.view.up - glm::dot(c.view.up, forward) * forward);
  const glm::vec3 top =
      c.view.target + up * distance * std::tan(glm::radians(c.view.fovYDegrees) * 0.5f);
  EXPECT_NEAR(ndc(top).y, 0.0f, 1e-4f);
}

TEST(DeepExrGeometry, FilesWithoutGeometryReadAsBefore) {
  const GeometricCapture c = toriCapture(Projection::Perspective);
  const fs::path path = test::freshCliDir("DeepExrGeometry", "plain") / "plain.exr";
  writeDeepExr(path, c.image);
  DeepReadReport report;
  std::vector<uint32_t> normals{1, 2, 3};
  const DeepImage image = readDeepExr(path, normals, &report);
  EXPECT_TRUE(normals.empty());
  EXPECT_FALSE(report.camera);
  EXPECT_FALSE(report.normals);
  EXPECT_FALSE(report.worldToCamera);
  EXPECT_EQ(image.fragments().size(), c.image.fragmentCount());
  // And a geometry file read without asking for normals is the same image.
  const fs::path geo = path.parent_path() / "geo.exr";
  writeDeepExr(geo, c.image, DeepExrGeometry{normalsOf(c), &c.view});
  const DeepImage plain = readDeepExr(geo);
  EXPECT_EQ(plain.offsets(), image.offsets());
  for (size_t i = 0; i < image.fragmentCount(); ++i)
    ASSERT_EQ(plain.fragments()[i].key(), image.fragments()[i].key());
}

TEST(DeepExrGeometry, NormalsWithoutACameraAreRefused) {
  const GeometricCapture c = toriCapture(Projection::Perspective);
  const fs::path path = test::freshCliDir("DeepExrGeometry", "nocamera") / "x.exr";
  EXPECT_THROW(writeDeepExr(path, c.image, DeepExrGeometry{normalsOf(c), nullptr}), Error);
  EXPECT_FALSE(fs::exists(path));
}

TEST(DeepExrGeometry, OiiotoolReadsTheFileAndInfoPrintsTheCamera) {
  const fs::path dir = test::freshCliDir("DeepExrGeometry", "oiio");
  const auto render =
      test::runCli("render --scene tori --size 64x48 -q -o " + (dir / "t.png").string() +
                   " --deep-out " + (dir / "t.exr").string());
  ASSERT_EQ(render.exitCode, 0) << render.output;
  const auto info = test::runCli("info -q " + (dir / "t.exr").string());
  ASSERT_EQ(info.exitCode, 0) << info.output;
  EXPECT_NE(info.output.find("normals: N.X, N.Y, N.Z (world space)"), std::string::npos);
  EXPECT_NE(info.output.find("capture camera: perspective, eye (2.6, 2, 3.4)"), std::string::npos)
      << info.output;
  EXPECT_NE(info.output.find("worldToCamera: ["), std::string::npos);
  EXPECT_NE(info.output.find("worldToNDC: ["), std::string::npos);
  EXPECT_EQ(info.output.find("ignored channels"), std::string::npos);

  ASSERT_EQ(std::system("oiiotool --version > /dev/null 2>&1"), 0) << "oiiotool is required";
  const std::string out = (dir / "oiio.txt").string();
  ASSERT_EQ(std::system(("oiiotool --info -v " + (dir / "t.exr").string() + " > " + out).c_str()),
            0);
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("N.X, N.Y, N.Z"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("worldToCamera:"), std::string::npos);
  EXPECT_NE(text.str().find("worldToNDC:"), std::string::npos);
  EXPECT_NE(text.str().find("deepimage:projection: \"perspective\""), std::string::npos);
}

}  // namespace
}  // namespace deepimage::sampling
