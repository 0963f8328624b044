// `deepimage dof` as a user runs it: an image out, HDR kept in EXR, and bad options refused with
// exit 2 before anything is written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "CliRunner.h"
#include "deepimage/ImageIO.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;
using test::freshCliDir;
using test::runCli;

TEST(DofCli, WritesAnImageOfTheRequestedSize) {
  const fs::path dir = freshCliDir("DofCli", "writes");
  const fs::path png = dir / "tori.png", exr = dir / "tori.exr";
  const std::string common = "dof --scene tori --size 64x40 --focus 5 --aperture 0.5 -q ";
  auto r = runCli(common + "-o " + png.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("HFR"), std::string::npos) << r.output;
  const Image image = readPng(png);
  EXPECT_EQ(image.width, 64);
  EXPECT_EQ(image.height, 40);
  r = runCli(common + "-o " + exr.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Image linear = readExr(exr);
  EXPECT_EQ(linear.width, 64);
  EXPECT_EQ(linear.pixels.size(), image.pixels.size());
}

TEST(DofCli, RaysAndLayersWriteImages) {
  const fs::path dir = freshCliDir("DofCli", "methods");
  for (const std::string method : {"rays", "layers"}) {
    const fs::path png = dir / (method + ".png");
    const auto r = runCli("dof --scene tori --size 48x32 --focus 5 --aperture 0.5 -q --method " +
                          method + " --rays 4 --layers 8 -o " + png.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find(method == "rays" ? "Rays, 4 rays" : "Layers, 8 CoC"), std::string::npos)
        << r.output;
    EXPECT_EQ(readPng(png).width, 48);
  }
}

TEST(DofCli, BadOptionsExitTwoAndWriteNothing) {
  const fs::path dir = freshCliDir("DofCli", "bad");
  const fs::path out = dir / "out.png";
  const std::pair<std::string, std::string> cases[] = {
      {"--scene tori --size 32x32", "names no depth of field"},
      {"--scene tori --focus 5", "names no depth of field"},
      {"--scene tori --focus 5 --fstop 0", "--fstop: expected a positive number"},
      {"--scene tori --focus -1 --fstop 2", "--focus: expected a positive number"},
      {"--scene tori --focus 5 --fstop 2 --aperture 1", "give one, not both"},
      {"--scene tori --focus 5 --fstop 2 --method blur",
       "--method blur: expected hfr, rays, layers or reference"},
      {"--scene tori --focus 5 --fstop 2 --method rays --rays 0", "--rays"},
      {"--scene tori --focus 5 --fstop 2 --method layers --layers 0", "--layers"},
      {"--scene tori --focus 5 --fstop 2 --method layers --layers x", "--layers"},
      {"--scene tori --focus 5 --fstop 2 --size 0x4", "size"},
      {"--scene nosuchscene --focus 5 --fstop 2", "nosuchscene"},
      {"--scene tori --view nosuchview --focus 5 --fstop 2", "nosuchview"},
      {"--scene grids --focus 5 --fstop 2", "orthographic"},
  };
  for (const auto& [args, needle] : cases) {
    SCOPED_TRACE(args);
    const auto r = runCli("dof " + args + " -q -o " + out.string());
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
  const auto r = runCli("dof --scene tori --focus 5 --fstop 2 -q -o " + (dir / "x.txt").string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.txt"));
}

TEST(DofCli, ReferenceTracesTheLensAndReportsConvergence) {
  const fs::path dir = freshCliDir("DofCli", "reference");
  const fs::path exr = dir / "ref.exr", json = dir / "ref.json";
  const auto r = runCli(
      "dof --scene tori --size 48x32 --focus 5 --aperture 0.5 --method reference "
      "--spp 8 --threads 2 -q -o " +
      exr.string() + " --json " + json.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("reference, 8 lens samples"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("convergence"), std::string::npos) << r.output;
  EXPECT_EQ(readExr(exr).width, 48);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(json));
  EXPECT_EQ(j["method"], "reference");
  EXPECT_EQ(j["spp"], 8);
  ASSERT_EQ(j["convergence"].size(), 3u);  // 2, 4, 8
  EXPECT_EQ(j["convergence"][2]["samples"], 8);
  EXPECT_GT(j["convergence"][0]["rmse"].get<double>(), 0.0);
}

TEST(DofCli, BenchTableDofComparesEachMethodWithTheReference) {
  // The bridge: procedural, HDR lamps, two views with DoF settings.
  const fs::path dir = freshCliDir("DofCli", "bench");
  const fs::path json = dir / "dof.json", md = dir / "dof.md";
  const auto r = runCli(
      "bench --table dof --scene bridge --view default,far --size 64x36 --spp 4 "
      "--repeat 1 --warmup 0 --threads 2 -q --json " +
      json.string() + " --markdown " + md.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(json));
  ASSERT_EQ(j["views"].size(), 2u);
  EXPECT_TRUE(j["views"][0]["hdr"].get<bool>());
  int hfr = 0;
  for (const nlohmann::json& row : j["rows"]) {
    if (row["method"] != "hfr") continue;
    ++hfr;
    EXPECT_GT(row["psnr"].get<double>(), 0.0) << row.dump();
    EXPECT_GT(row["ssim"].get<double>(), 0.0) << row.dump();
    EXPECT_LE(row["ssim"].get<double>(), 1.0) << row.dump();
    EXPECT_GT(row["ms"].get<double>(), 0.0) << row.dump();
  }
  EXPECT_EQ(hfr, 2);
  EXPECT_TRUE(fs::exists(md));
  // A view without a DoF setting is refused before any work.
  const auto bad = runCli("bench --table dof --scene tori --size 32x32 -q");
  EXPECT_EQ(bad.exitCode, 2) << bad.output;
  EXPECT_NE(bad.output.find("names no depth of field"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace deepimage
