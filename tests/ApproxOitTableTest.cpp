// `deepimage bench --table approx`: every approximation on one capture against its exact
// resolve, as JSON and Markdown, with the reversed-order columns.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "CliRunner.h"
#include "deepimage/ApproxOit.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

TEST(ApproxOitTable, BenchWritesEveryApproximationAgainstTheExactImage) {
  const fs::path dir = test::freshCliDir("ApproxOitTable", "tori");
  const fs::path json = dir / "approx.json", md = dir / "approx.md";
  const auto r = test::runCli(
      "bench --table approx --scene tori --size 64x48 --repeat 1 "
      "--warmup 0 -q --json " +
      json.string() + " --markdown " + md.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["approx_views"].size(), 1u);
  const nlohmann::json& v = j["approx_views"][0];
  EXPECT_EQ(v["scene"], "tori");
  EXPECT_EQ(v["peak"], 8);  // the tori at 64x48 are at most 8 deep
  EXPECT_TRUE(v["rbsg_exact"].get<bool>());
  EXPECT_TRUE(v["reversed_exact_same"].get<bool>());
  EXPECT_GT(v["capture_ms"].get<double>(), 0.0);
  const std::vector<ApproxTechnique> all = allApproxTechniques();
  ASSERT_EQ(v["rows"].size(), all.size());
  for (size_t i = 0; i < all.size(); ++i) {
    const nlohmann::json& row = v["rows"][i];
    const std::string name = row["technique"];
    EXPECT_EQ(name, all[i].name());
    EXPECT_EQ(row["bytes_per_pixel"], all[i].memoryPerPixel()) << name;
    EXPECT_EQ(row["passes"], all[i].geometryPasses()) << name;
    const double rmse = row["error"]["rmse"], flip = row["error"]["flip"];
    // The reversed capture is resolved for the order-dependent methods only.
    ASSERT_EQ(row["reversed_vs_forward"].is_null(), !all[i].orderDependent()) << name;
    if (name == "KBUFFER:k=8" || name == "KBUFFER:k=16") {
      // k at or above the depth complexity: the exact composite to the bit, either order
      EXPECT_EQ(rmse, 0.0) << name;
      EXPECT_TRUE(row["error"]["psnr"].is_null()) << name;  // infinite
      EXPECT_EQ(flip, 0.0) << name;
      EXPECT_EQ(row["reversed_vs_forward"]["rmse"], 0.0) << name;
      EXPECT_EQ(row["reversed_error"]["rmse"], 0.0) << name;
    } else if (name.rfind("WBOIT", 0) == 0) {
      EXPECT_GT(rmse, 1e-4) << name;
      EXPECT_GT(flip, 0.0) << name;
    }
    if (name == "KBUFFER:k=4" || name == "MLAB:k=4") {
      EXPECT_GT(row["reversed_vs_forward"]["rmse"].get<double>(), 1e-5) << name;
    }
  }
  std::ifstream mdIn(md);
  const std::string text{std::istreambuf_iterator<char>(mdIn), {}};
  EXPECT_NE(text.find("| KBUFFER:k=16 |"), std::string::npos);
  EXPECT_NE(text.find("PSNR (dB) against the exact image, every view"), std::string::npos);
}

TEST(ApproxOitTable, ChosenTechniquesAndWhatCannotRun) {
  const fs::path dir = test::freshCliDir("ApproxOitTable", "chosen");
  const fs::path json = dir / "two.json";
  auto r = test::runCli(
      "bench --table approx --scene tori --size 32x24 --repeat 1 --warmup 0 "
      "-q --technique MLAB:k=2,MBOIT:trig=3 --json " +
      json.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["approx_views"][0]["rows"].size(), 2u);
  EXPECT_EQ(j["approx_views"][0]["rows"][1]["technique"], "MBOIT:trig=3");
  r = test::runCli("bench --table approx --scene tori --size 32x24 -q --technique BMA-RBS-L");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("unknown approximate technique"), std::string::npos) << r.output;
  r = test::runCli("bench --table approx --scene tori --size 32x24 -q --backend gl");
  EXPECT_EQ(r.exitCode, 2) << r.output;
}

// --out: the JSON, the Markdown and the error-against-time plot (python3 with matplotlib, as
// the other bench reports).
TEST(ApproxOitTable, OutWritesTheReportAndItsPlot) {
  const fs::path dir = test::freshCliDir("ApproxOitTable", "out") / "report";
  const auto r = test::runCli(
      "bench --table approx --scene tori --size 32x24 --repeat 1 "
      "--warmup 0 -q --technique WBOIT,MLAB:k=4 --out " +
      dir.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* name : {"approx.json", "approx.md", "approx-error-vs-time.png"})
    EXPECT_GT(fs::file_size(dir / name), 100u) << name;
}

}  // namespace
}  // namespace deepimage
