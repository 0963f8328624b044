// The thin lens of thesis section 8.3 against hand-worked numbers, and the views' DoF settings
// in the scene library and the JSON scene format.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"
#include "deepimage/ThinLens.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

TEST(DofThinLens, CocMatchesHandWorkedValues) {
  // A = 0.1, F = 10, fov 90 degrees (tan 45 = 1), Vh = 1000 pixels.
  // Eq 8.6: c = A Vh (u - F) / (u 2 F tan(theta / 2)) = 100 (u - 10) / (20 u).
  //   u = 20: c = 100 * 10 / 400 = 2.5 pixels, r = 1.25.
  //   u = 5:  c = 100 * -5 / 100 = -5 pixels, r = -2.5 (in front: negative).
  //   u = 1e6: c -> 100 / 20 = 5 (the background's limit), within 100 * 10 / 2e7 = 5e-5.
  const ThinLens lens({.apertureDiameter = 0.1f, .focusDistance = 10.0f}, 90.0f, 1000);
  EXPECT_NEAR(lens.cocDiameter(20.0f), 2.5f, 1e-5f);
  EXPECT_NEAR(lens.cocRadius(20.0f), 1.25f, 1e-5f);
  EXPECT_NEAR(lens.cocDiameter(5.0f), -5.0f, 1e-5f);
  EXPECT_NEAR(lens.cocRadius(5.0f), -2.5f, 1e-5f);
  EXPECT_NEAR(lens.cocDiameter(1e6f), 5.0f, 1e-4f);
  // Fov 60 degrees (tan 30 = 0.57735), Vh = 600, A = 0.3, F = 2, u = 4:
  //   c = 0.3 * 600 * 2 / (4 * 2 * 2 * 0.57735) = 360 / 9.2376 = 38.971 pixels.
  const ThinLens wide({.apertureDiameter = 0.3f, .focusDistance = 2.0f}, 60.0f, 600);
  EXPECT_NEAR(wide.cocDiameter(4.0f), 38.971f, 2e-3f);
}

TEST(DofThinLens, SignFlipsAtTheFocusPlaneAndIsZeroThere) {
  const ThinLens lens({.fNumber = 2.8f, .focusDistance = 3.0f}, 45.0f, 480);
  EXPECT_EQ(lens.cocDiameter(3.0f), 0.0f);
  EXPECT_LT(lens.cocDiameter(2.9f), 0.0f);
  EXPECT_LT(lens.cocDiameter(0.5f), lens.cocDiameter(2.9f));  // nearer blurs more
  EXPECT_GT(lens.cocDiameter(3.1f), 0.0f);
  EXPECT_GT(lens.cocDiameter(30.0f), lens.cocDiameter(3.1f));
}

TEST(DofThinLens, FNumberFixesTheFieldOfView) {
  // h = 0.024, fov 90: v0 = h / (2 tan 45) = 0.012 (eq 8.1). F = 10: 1/f = 1/10 + 1/0.012
  //   = 83.4333, f = 0.0119856 (eq 8.2). N = 2: A = f / N = 0.0059928.
  const ThinLens lens({.fNumber = 2.0f, .focusDistance = 10.0f}, 90.0f, 1000);
  EXPECT_NEAR(lens.imageDistance(), 0.012f, 1e-7f);
  EXPECT_NEAR(lens.focalLength(), 0.0119856f, 1e-7f);
  EXPECT_NEAR(lens.apertureDiameter(), 0.0059928f, 1e-7f);
  // Halving the f-number doubles the aperture and every CoC.
  const ThinLens open({.fNumber = 1.0f, .focusDistance = 10.0f}, 90.0f, 1000);
  EXPECT_NEAR(open.cocDiameter(20.0f), 2.0f * lens.cocDiameter(20.0f), 1e-6f);
}

TEST(DofThinLens, RefusesBadSettings) {
  EXPECT_THROW(ThinLens({.fNumber = 0.0f, .focusDistance = 1.0f}, 45.0f, 100), Error);
  EXPECT_THROW(ThinLens({.fNumber = 2.0f, .focusDistance = -1.0f}, 45.0f, 100), Error);
  EXPECT_THROW(ThinLens({.focusDistance = 1.0f}, 45.0f, 100), Error);
  EXPECT_THROW(ThinLens({.fNumber = 2.0f, .focusDistance = 1.0f}, 180.0f, 100), Error);
  EXPECT_THROW(ThinLens({.apertureDiameter = NAN, .focusDistance = 1.0f}, 45.0f, 100), Error);
}

class DofSceneTest : public ::testing::Test {
 protected:
  void SetUp() override {
    mDir = fs::temp_directory_path() / ("deepimage-dof-test-" + std::to_string(getpid()));
    fs::create_directories(mDir);
    std::ofstream(mDir / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(mDir, ec);
  }
  Scene load(const std::string& views) {
    const fs::path path = mDir / "s.json";
    std::ofstream(path) << R"({"objects": [{"mesh": "tri.obj"}], "views": [)" + views + "]}";
    return loadJsonScene(path, DataPaths{fs::path(), fs::path()});
  }
  fs::path mDir;
};

TEST_F(DofSceneTest, JsonViewsCarryTheirDof) {
  const Scene scene = load(R"({"name": "a", "eye": [0, 0, 5], "dof": {"focus": 4, "fstop": 2.8}},
      {"name": "b", "eye": [0, 0, 5], "dof": {"focus": 3, "aperture": 0.1, "sensor": 0.036}},
      {"name": "c", "eye": [0, 0, 5]})");
  ASSERT_TRUE(scene.findView("a")->dof.has_value());
  EXPECT_EQ(scene.findView("a")->dof->focusDistance, 4.0f);
  EXPECT_EQ(*scene.findView("a")->dof->fNumber, 2.8f);
  EXPECT_EQ(*scene.findView("b")->dof->apertureDiameter, 0.1f);
  EXPECT_EQ(scene.findView("b")->dof->sensorHeight, 0.036f);
  EXPECT_FALSE(scene.findView("c")->dof.has_value());
}

TEST_F(DofSceneTest, BadDofIsAOneLineErrorNamingTheKey) {
  const std::pair<std::string, std::string> cases[] = {
      {R"("dof": 3)", "views[0].dof: expected an object"},
      {R"("dof": {"fstop": 2})", "views[0].dof: missing \"focus\""},
      {R"("dof": {"focus": 2})", "exactly one of \"fstop\" and \"aperture\""},
      {R"("dof": {"focus": 2, "fstop": 2, "aperture": 1})", "exactly one of"},
      {R"("dof": {"focus": -2, "fstop": 2})", "focus distance must be a positive number"},
      {R"("dof": {"focus": 2, "fstop": 0})", "f-number must be a positive number"},
      {R"("dof": {"focus": 2, "fstop": "wide"})", "views[0].dof.fstop: expected a number"},
      {R"("dof": {"focus": 2, "fstop": 2, "blades": 6})", "views[0].dof.blades: unknown key"},
      {R"("projection": "orthographic", "dof": {"focus": 2, "fstop": 2})", "needs a perspective"},
  };
  for (const auto& [view, needle] : cases) {
    SCOPED_TRACE(view);
    try {
      load(R"({"eye": [0, 0, 5], )" + view + "}");
      ADD_FAILURE() << "no error";
    } catch (const FileError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("s.json"), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

}  // namespace
}  // namespace deepimage
