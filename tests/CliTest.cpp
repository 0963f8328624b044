// The command line as a user meets it: help, exit codes, clear errors, no partial files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "CliRunner.h"
#include "deepimage/ImageIO.h"

namespace {

namespace fs = std::filesystem;

using Result = deepimage::test::CliResult;

Result run(const std::string& args) {
  return deepimage::test::runCli(args);
}

fs::path tempDir() {
  return deepimage::test::cliTempDir("cli");
}

TEST(Cli, HelpOnEveryCommand) {
  for (const char* args : {"--help", "render --help", "scenes --help"}) {
    const Result r = run(args);
    EXPECT_EQ(r.exitCode, 0) << args;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << args << ": " << r.output;
  }
}

TEST(Cli, RendersALibraryScene) {
  const fs::path out = tempDir() / "grids.png";
  const Result r = run("render --scene grids --size 64x48 -q -o " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("fragments:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("peak"), std::string::npos);
  EXPECT_NE(r.output.find("raster"), std::string::npos);
  const deepimage::Image image = deepimage::readPng(out);
  EXPECT_EQ(image.width, 64);
  EXPECT_EQ(image.height, 48);
}

TEST(Cli, BadArgumentsExitWithTwoAndWriteNothing) {
  const fs::path dir = tempDir();
  const fs::path out = dir / "bad.png";
  fs::remove(out);
  struct Case {
    std::string args;
    std::string message;
  } cases[] = {
      {"render --scene grids --size 64by48 -o " + out.string(), "WIDTHxHEIGHT"},
      {"render --scene grids --size 0x48 -o " + out.string(), "between 1 and 16384"},
      {"render --scene nosuchscene -o " + out.string(), "no such scene or file"},
      {"render --scene grids --view nosuchview --size 8x8 -o " + out.string(), "has the views"},
      {"render --scene grids --size 8x8 -o " + (dir / "bad.jpg").string(), "unsupported image"},
      {"render --scene grids --size 8x8 -o " + (dir / "missing/dir.png").string(),
       "does not exist"},
      {"render --scene grids --threads 0 -o " + out.string(), "threads"},
      {"render --scene grids --shading shiny -o " + out.string(), "shading"},
      {"render", "--scene is required"},
      {"frobnicate", ""},
  };
  for (const Case& c : cases) {
    const Result r = run(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
    EXPECT_FALSE(fs::exists(dir / "bad.jpg")) << c.args;
  }
}

TEST(Cli, MalformedSceneFileNamesTheFile) {
  const fs::path dir = tempDir();
  const fs::path obj = dir / "broken.obj";
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  const fs::path out = dir / "broken.png";
  const Result r = run("render --scene " + obj.string() + " --size 16x16 -o " + out.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find(obj.string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, StatsWritesHistogramAndFalseColour) {
  const fs::path dir = tempDir();
  const fs::path csv = dir / "dc.csv", png = dir / "dc.png";
  const Result r = run("stats --scene planes --view rev --size 64x36 -q --histogram " +
                       csv.string() + " --dc-image " + png.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("(log scale)"), std::string::npos) << r.output;
  // The histogram accounts for every pixel exactly once.
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "depth_complexity,pixels");
  uint64_t pixels = 0;
  while (std::getline(in, line)) pixels += std::stoull(line.substr(line.find(',') + 1));
  EXPECT_EQ(pixels, 64u * 36u);
  const deepimage::Image image = deepimage::readPng(png);
  EXPECT_EQ(image.width, 64);
}

TEST(Cli, RenderReportsTechniqueLayoutAndMemory) {
  for (const char* lfb :
       {"brute-force", "linked-lists", "linked-pages", "linearized", "coalesced"}) {
    const Result r = run(std::string("render --scene tori --size 48x32 -q --stats --lfb ") + lfb +
                         " --technique RBS-G --predict 10");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find(std::string(lfb) + " LFB, RBS-G"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("fragment data"), std::string::npos) << r.output;
  }
  const Result tight = run("render --scene tori --size 64x64 -q --max-memory 1K");
  EXPECT_EQ(tight.exitCode, 2) << tight.output;
  EXPECT_NE(tight.output.find("--max-memory"), std::string::npos) << tight.output;
  const Result bad = run("render --scene tori --size 8x8 -q --technique BMA-QS");
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.output.find("unknown technique"), std::string::npos) << bad.output;
}

TEST(Cli, StatsJsonRecordsWhatRanAndWhatItCost) {
  const fs::path json = tempDir() / "render-stats.json";
  const Result r = run("render --scene tori --size 48x32 -q --lfb linked-pages --threads 2 "
                       "--technique BMA-IMS --stats-json " +
                       json.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("backend"), "cpu");
  EXPECT_EQ(j.at("technique"), "BMA-IMS");
  EXPECT_EQ(j.at("lfb"), "linked-pages");
  EXPECT_EQ(j.at("threads"), 2);
  EXPECT_EQ(j.at("width"), 48);
  EXPECT_GT(j.at("fragments").get<uint64_t>(), 0u);
  EXPECT_GE(j.at("memory_total_bytes").get<uint64_t>(), j.at("fragments").get<uint64_t>() * 8);
  EXPECT_TRUE(j.at("lfb_stages_ms").contains("main render")) << j.dump(2);
  EXPECT_FALSE(j.contains("gl_resolve"));
}

TEST(Cli, BenchPrintsTablesAndJson) {
  const fs::path json = tempDir() / "bench.json";
  const Result r =
      run("bench --scene planes --view fwd,rev --size 48x32 --repeat 1 --warmup 0 "
          "-q --technique BASE-IS,BMA-RBS-L,RBS-G --json " +
          json.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("Speedup over BASE-IS"), std::string::npos) << r.output;
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"resolve_ms\""), std::string::npos);
  EXPECT_EQ(text.find("\"exact\": false"), std::string::npos) << text;
}

TEST(Cli, BenchReportWritesTablesJsonAndPlots) {
  const fs::path out = tempDir() / "report";
  const Result r =
      run("bench --scene planes --view rev --size 48x32 --repeat 1 --warmup 0 -q "
          "--out " +
          out.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::ifstream in(out / "bench.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  // The thesis's seven techniques and the vqsort peer, each exact, and the Embree peer, static
  // and dynamic, which agrees within a tolerance.
  std::set<std::string> techniques;
  for (const auto& row : j.at("rows")) {
    techniques.insert(row.at("technique").get<std::string>());
    if (row.at("technique").get<std::string>().rfind("EMBREE", 0) == 0)
      EXPECT_GT(row.at("agreement_within_2_255").get<double>(), 0.99) << row.dump();
    else
      EXPECT_TRUE(row.at("exact").get<bool>()) << row.dump();
  }
  EXPECT_EQ(techniques.size(), 10u);
  EXPECT_TRUE(techniques.count("BASE-VQ"));
  EXPECT_TRUE(techniques.count("EMBREE static"));
  EXPECT_TRUE(techniques.count("EMBREE dynamic"));
  // Fig 3.11: one point per layout; Fig 4.6: the histogram covers every pixel once.
  EXPECT_EQ(j.at("lfb_points").size(), 5u);
  uint64_t pixels = 0;
  for (const auto& n : j.at("histograms").at(0).at("pixels")) pixels += n.get<uint64_t>();
  EXPECT_EQ(pixels, 48u * 32u);
  EXPECT_GE(j.at("sort_sweep").size(), 8u * 10u);
  for (const char* png : {"techniques.png", "lfb-time-vs-fragments.png", "sort-kernels.png",
                          "depth-histograms.png"}) {
    std::ifstream f(out / png, std::ios::binary);
    char magic[4] = {};
    f.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << png;
  }
  const Result both = run("bench --scene planes --size 8x8 -q --out " + out.string() + " --json " +
                          (out / "x.json").string());
  EXPECT_EQ(both.exitCode, 2) << both.output;
}

TEST(Cli, DeepOutFlattensToTheRenderedImage) {
  const fs::path dir = tempDir();
  const fs::path exr = dir / "tori.exr", png = dir / "tori.png", flat = dir / "flat.png";
  const Result r = run("render --scene tori --size 96x54 -q --technique RBS-G --deep-out " +
                       exr.string() + " -o " + png.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // The library scenes' background (MeshBuilder.cpp): dark grey, opaque, in linear light.
  const Result f = run("flatten " + exr.string() + " " + flat.string() +
                       " --background 0.0134,0.0134,0.0153,1");
  ASSERT_EQ(f.exitCode, 0) << f.output;
  const deepimage::Image a = deepimage::readPng(png), b = deepimage::readPng(flat);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) ASSERT_NEAR(a.pixels[i][c], b.pixels[i][c], 1.01f / 255.0f) << i;
  const Result bad =
      run("render --scene tori --size 8x8 -q --deep-out " + (dir / "x.png").string());
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.output.find(".exr"), std::string::npos) << bad.output;
}

TEST(Cli, ScenesListsTheThesisSet) {
  const Result r = run("scenes --names");
  ASSERT_EQ(r.exitCode, 0);
  for (const char* name : {"grids", "planes", "tori", "hairball", "smoke", "fence", "powerplant",
                           "atrium", "dragon", "bunny"})
    EXPECT_NE(r.output.find(name), std::string::npos) << name;
}

}  // namespace
