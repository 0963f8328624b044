// The peers of deepimage bench (issue 23): the Embree backend reuses a static scene's BVH and
// builds a dynamic one every frame; bench reports both in one run, the static build outside the
// timed frames; --visibility adds constant-shading rows on both sides that agree as the Embree
// tests define; the GL peer on llvmpipe runs, and stops at its time limit.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "CliRunner.h"
#include "ImageExpect.h"
#include "deepimage/Backend.h"
#include "deepimage/DataPaths.h"
#include "deepimage/SceneLibrary.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

bool hasBuildStage(const Frame& frame) {
  for (const FrameStage& s : frame.stages)
    if (s.phase == StagePhase::Build) return true;
  return false;
}

TEST(EmbreeBackend, AStaticSceneBuildsItsBvhOnceADynamicOneEveryFrame) {
  if (!backendInfo(BackendKind::Embree).available) GTEST_SKIP() << "built without Embree";
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const Scene copy = scene;  // the same geometry in another object: a BVH of its own
  const View& view = scene.views.front();
  FrameOptions o;
  o.width = 64;
  o.height = 48;
  o.threads = 2;
  o.readCounts = false;
  const std::unique_ptr<Backend> embree = makeBackend(BackendKind::Embree);
  Frame dynamic, first, second, other;
  embree->capture(scene, view, o, dynamic);
  embree->resolve(scene.background, o, dynamic);
  o.reuseBvh = true;
  embree->capture(scene, view, o, first);
  embree->resolve(scene.background, o, first);
  embree->capture(scene, view, o, second);
  embree->resolve(scene.background, o, second);
  EXPECT_TRUE(hasBuildStage(dynamic));
  EXPECT_TRUE(hasBuildStage(first));
  EXPECT_FALSE(hasBuildStage(second));
  // The reused frame's time is its render alone; the building frame's holds the build.
  ASSERT_TRUE(second.embree && first.embree);
  EXPECT_NEAR(second.captureMs + second.resolveMs, second.embree->renderMs, 1e-9);
  EXPECT_NEAR(first.captureMs + first.resolveMs, first.embree->buildMs + first.embree->renderMs,
              1e-9);
  EXPECT_TRUE(test::sameImage(dynamic.image, second.image));
  EXPECT_TRUE(test::sameImage(first.image, second.image));
  embree->capture(copy, view, o, other);
  EXPECT_TRUE(hasBuildStage(other));
  // A dynamic frame after static ones builds again.
  o.reuseBvh = false;
  embree->capture(copy, view, o, other);
  EXPECT_TRUE(hasBuildStage(other));
}

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

const nlohmann::json* findRow(const nlohmann::json& j, const std::string& technique,
                              const std::string& shading) {
  for (const nlohmann::json& r : j.at("rows"))
    if (r.at("technique") == technique && r.value("shading", "") == shading) return &r;
  return nullptr;
}

TEST(EmbreePeersCli, BenchReportsStaticAndDynamicPeersAndVisibilityRows) {
  if (!backendInfo(BackendKind::Embree).available) GTEST_SKIP() << "built without Embree";
  const fs::path json = test::freshCliDir("EmbreePeers", "bench") / "bench.json";
  const auto r = test::runCli(
      "bench --scene tori --size 64x48 --repeat 2 --warmup 0 -q --technique BASE-IS,RBS-G "
      "--embree --visibility --json " +
      json.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* expected : {"EMBREE static T", "EMBREE dynamic / fastest", "BVH build (once)",
                               "Visibility only", "EMBREE static constant T", "| RBS-G constant |"})
    EXPECT_NE(r.output.find(expected), std::string::npos) << expected << "\n" << r.output;
  const nlohmann::json j = readJson(json);
  for (const std::string shading : {"", "constant"}) {
    SCOPED_TRACE("shading '" + shading + "'");
    const nlohmann::json* stat = findRow(j, "EMBREE static", shading);
    const nlohmann::json* dyn = findRow(j, "EMBREE dynamic", shading);
    ASSERT_TRUE(stat && dyn) << j.dump(2);
    // Static: the BVH built once, apart; no timed frame holds a build.
    EXPECT_GT(stat->at("bvh_build_ms").get<double>(), 0.0);
    EXPECT_FALSE(stat->at("stages_ms").contains("build BVH")) << stat->dump(2);
    EXPECT_TRUE(stat->at("stages_ms").contains("trace"));
    // Dynamic: every timed frame builds, and T holds it.
    EXPECT_FALSE(dyn->contains("bvh_build_ms"));
    ASSERT_TRUE(dyn->at("stages_ms").contains("build BVH")) << dyn->dump(2);
    EXPECT_GT(dyn->at("total_ms").get<double>(), 0.0);
    for (const nlohmann::json* peer : {stat, dyn}) {
      EXPECT_GE(peer->at("agreement_within_2_255").get<double>(), 0.995) << peer->dump(2);
      EXPECT_GT(peer->at("cpu_ms").get<double>(), 0.0) << peer->dump(2);
    }
    EXPECT_EQ(stat->at("fragments"), dyn->at("fragments"));
    for (const char* t : {"BASE-IS", "RBS-G"}) {
      const nlohmann::json* row = findRow(j, t, shading);
      ASSERT_TRUE(row) << t;
      EXPECT_TRUE(row->at("exact").get<bool>()) << row->dump(2);
      EXPECT_GT(row->at("cpu_ms").get<double>(), 0.0) << row->dump(2);
    }
  }
  // Constant shading takes the lighting out: the rasterizer's rows hold the same fragments.
  EXPECT_EQ(findRow(j, "RBS-G", "")->at("fragments"),
            findRow(j, "RBS-G", "constant")->at("fragments"));
}

TEST(EmbreePeersCli, GlPeerRunsOnSoftwareGlAndStopsAtItsLimit) {
  const fs::path dir = test::freshCliDir("EmbreePeers", "gl");
  const std::string common =
      "bench --scene tori --size 48x32 --repeat 1 --warmup 0 -q --technique RBS-G,BMA-RBS-L "
      "--gl-peer ";
  const auto ran = test::runCli(common + "--json " + (dir / "ran.json").string());
  ASSERT_EQ(ran.exitCode, 0) << ran.output;
  const nlohmann::json j = readJson(dir / "ran.json");
  const nlohmann::json* gl = findRow(j, "GL software", "");
  ASSERT_TRUE(gl) << j.dump(2);
  EXPECT_FALSE(gl->value("skipped", false)) << gl->dump(2);
  EXPECT_GT(gl->at("total_ms").get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(gl->at("identical_to_cpu").get<double>(), 1.0) << gl->dump(2);
  EXPECT_NE(gl->at("note").get<std::string>().find("llvmpipe"), std::string::npos) << gl->dump(2);
  EXPECT_NE(ran.output.find("GL software / fastest"), std::string::npos) << ran.output;

  // A limit no GL process can meet (its context alone takes longer): the view reads "over".
  const auto start = std::chrono::steady_clock::now();
  const auto over =
      test::runCli(common + "--gl-peer-limit 0.001 --json " + (dir / "over.json").string());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(over.exitCode, 0) << over.output;
  const nlohmann::json k = readJson(dir / "over.json");
  const nlohmann::json* skipped = findRow(k, "GL software", "");
  ASSERT_TRUE(skipped) << k.dump(2);
  EXPECT_TRUE(skipped->value("skipped", false)) << skipped->dump(2);
  EXPECT_EQ(skipped->at("note").get<std::string>().rfind("over 0.001 s", 0), 0u)
      << skipped->dump(2);
  EXPECT_NE(over.output.find("over 0.001 s"), std::string::npos) << over.output;
  EXPECT_LT(seconds, 60.0);

  const auto refused = test::runCli(common + "--gl-peer-limit 0");
  EXPECT_EQ(refused.exitCode, 2) << refused.output;
  EXPECT_NE(refused.output.find("--gl-peer-limit"), std::string::npos) << refused.output;
  const auto onGl = test::runCli("bench --backend gl --scene tori --size 48x32 --embree");
  EXPECT_EQ(onGl.exitCode, 2) << onGl.output;
}

}  // namespace
}  // namespace deepimage
