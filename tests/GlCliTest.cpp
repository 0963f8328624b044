// deepimage render and bench with --backend gl, as a user runs them: the same report as the
// CPU path, the same image file, and clear refusals (exit 2) for what the GL backend lacks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <utility>

#include "CliRunner.h"
#include "deepimage/ImageIO.h"

namespace {

namespace fs = std::filesystem;
using deepimage::test::runCli;

TEST(GlCli, RenderWritesTheSameImageAsTheCpu) {
  const fs::path dir = deepimage::test::cliTempDir("GlCli");
  const std::string common = " --scene smoke --size 64x48 -q --technique BMA-IMS --lfb lp";
  const auto gl =
      runCli("render --backend gl" + common + " --stats -o " + (dir / "gl.png").string());
  ASSERT_EQ(gl.exitCode, 0) << gl.output;
  for (const char* expected : {"GL backend (", "fragments:", "capture: main render",
                               "resolve: sort + composite", "head pointers"})
    EXPECT_NE(gl.output.find(expected), std::string::npos) << expected << "\n" << gl.output;
  const auto cpu = runCli("render" + common + " -o " + (dir / "cpu.png").string());
  ASSERT_EQ(cpu.exitCode, 0) << cpu.output;
  const auto compute = runCli("render --backend gl --gl-resolve compute" + common + " -o " +
                              (dir / "compute.png").string());
  ASSERT_EQ(compute.exitCode, 0) << compute.output;
  for (const char* expected : {"compute resolve", "resolve: interval lists"})
    EXPECT_NE(compute.output.find(expected), std::string::npos) << expected << "\n"
                                                                << compute.output;
  const deepimage::Image a = deepimage::readPng(dir / "gl.png");
  const deepimage::Image b = deepimage::readPng(dir / "cpu.png");
  const deepimage::Image c = deepimage::readPng(dir / "compute.png");
  EXPECT_TRUE(a.pixels == b.pixels);
  EXPECT_TRUE(c.pixels == b.pixels);
}

TEST(GlCli, StatsJsonNamesTheDeviceAndResolveStage) {
  const fs::path json = deepimage::test::cliTempDir("GlCli") / "gl-stats.json";
  const auto r = runCli(
      "render --backend gl --gl-resolve compute --scene tori --size 32x24 -q "
      "--technique RBS-G --stats-json " +
      json.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("backend"), "gl");
  EXPECT_EQ(j.at("technique"), "RBS-G");
  EXPECT_EQ(j.at("gl_resolve"), "compute");
  EXPECT_FALSE(j.at("device").get<std::string>().empty());
  EXPECT_FALSE(j.contains("threads"));
  EXPECT_GT(j.at("fragments").get<uint64_t>(), 0u);
}

// Exit 2 is also what a machine without a GL context gets: each refusal must say why.
TEST(GlCli, RefusesWhatTheGlBackendCannotDo) {
  const std::pair<const char*, const char*> refusals[] = {
      {"--technique REFERENCE", "no REFERENCE technique"},
      {"--lfb ll --technique RBS-G", "addressable lists"},
      {"--technique RBS-G --max-frags 8", "--max-frags is not supported"},
      {"--threads 2", "no meaning with --backend gl"},
      {"--backend vulkan", "vulkan not in"},
      {"--gl-resolve vertex", "vertex not in"}};
  for (const auto& [args, why] : refusals) {
    const auto r = runCli(std::string("render --backend gl --scene tori --size 16x16 -q ") + args);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find(why), std::string::npos) << args << ": " << r.output;
    EXPECT_EQ(r.output.find("no headless OpenGL"), std::string::npos) << args << ": " << r.output;
  }
  // GL options on the other backends are mistakes, not silently ignored.
  for (const char* args : {"render --scene tori --size 16x16 -q --gl-resolve compute",
                           "bench --scene tori --size 16x16 -q --gl-resolve compute"}) {
    const auto r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find("--backend gl only"), std::string::npos) << r.output;
  }
}

TEST(GlCli, BenchChecksEveryFrameAgainstTheCpu) {
  const fs::path json = deepimage::test::cliTempDir("GlCli") / "bench.json";
  const auto r = runCli(
      "bench --backend gl --scene planes --view rev --size 48x32 --repeat 1 "
      "--warmup 0 -q --technique BASE-IS,BMA-RBS-L --gl-resolve fragment,compute --json " +
      json.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("GL backend"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| BMA-RBS-L |"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("| BMA-RBS-L (compute) |"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(json));
}

}  // namespace
