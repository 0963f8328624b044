// `deepimage view --script` under Xvfb on llvmpipe: a script through two techniques and two
// layouts whose screenshots are `deepimage render` of the same cameras, to the bit on the CPU
// backend and on the GL backend (exact on these views today). Skips only without xvfb-run,
// which scripts/install-deps.sh installs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "CliRunner.h"
#include "ImageExpect.h"
#include "deepimage/ImageIO.h"

namespace deepimage::test {
namespace {

constexpr const char* kSize = "96x64";

bool haveXvfb() {
  return std::system("command -v xvfb-run > /dev/null 2>&1") == 0;
}

std::string fileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs `deepimage view` under its own Xvfb server (xvfb-run -a picks a free display).
CliResult runViewUnderXvfb(const std::string& args) {
  // -a searches from -n for a free display: starting from one of its own keeps two tests run
  // side by side (ctest -j) from racing for the same one.
  const std::string cmd = "xvfb-run -a -n " + std::to_string(100 + getpid() % 800) +
                          " -s '-screen 0 640x480x24' " + std::string(DEEPIMAGE_CLI) + " view " +
                          args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  CliResult r{-1, ""};
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

void checkScriptAgainstRender(const std::string& backend) {
  if (!haveXvfb())
    GTEST_SKIP() << "xvfb-run is not installed (scripts/install-deps.sh installs xvfb): the "
                    "scripted viewer test needs an X server";
  const auto dir = freshCliDir("ViewerScripted", backend);
  const std::string d = dir.string() + "/";
  // Frame 0: linked lists, BASE-IS, the front view. Frame 1: the linearized layout, BMA-RBS-L,
  // a camera the script gives. Frame 2 passes between keyframes. Frame 3: BMA-IS keeping the
  // nearest 3 fragments (MAX_FRAGS changes the image: the settings did reach the frame).
  // Frame 4: the depth-complexity overlay. Frame 5: a smaller window. "@/" is the test's folder.
  std::string script = R"({"keyframes": [
    {"frame": 0, "view": "front", "set": {"technique": "BASE-IS", "lfb": "linked-lists"},
     "screenshot": "@/s0.exr"},
    {"frame": 1, "camera": {"eye": [1.5, 2.25, 6.5], "target": [0.25, 0, 0], "fov": 40},
     "set": {"technique": "BMA-RBS-L", "lfb": "linearized"}, "screenshot": "@/s1.png",
     "save_view": "@/v1.json", "deep_out": "@/d1.exr"},
    {"frame": 3, "view": "top", "set": {"technique": "BMA-IS", "max_frags": 3},
     "screenshot": "@/s3.png", "window_screenshot": "@/w3.png"},
    {"frame": 4, "set": {"overlay": true, "max_frags": 0}, "screenshot": "@/s4.png"},
    {"frame": 5, "window_size": [64, 48], "set": {"overlay": false}, "screenshot": "@/s5.png"}
  ]})";
  for (size_t at; (at = script.find("@/")) != std::string::npos;) script.replace(at, 2, d);
  std::ofstream(dir / "script.json") << script;
  const CliResult view = runViewUnderXvfb("--scene tori --backend " + backend + " --size " + kSize +
                                          " --script " + d + "script.json --exit");
  ASSERT_EQ(view.exitCode, 0) << view.output;
  EXPECT_NE(view.output.find("frames/s"), std::string::npos) << view.output;
  for (const char* ran :
       {"frame 0: ", "linked-lists", "BASE-IS", "frame 1: ", "BMA-RBS-L", "frame 3: ", "BMA-IS"})
    EXPECT_NE(view.output.find(ran), std::string::npos) << ran << " in\n" << view.output;
  if (backend == "gl") {
    EXPECT_NE(view.output.find("GL backend"), std::string::npos) << view.output;
  }

  const std::string common = " --scene tori --backend " + backend + " --size " + kSize + " -q ";
  const CliResult r0 = runCli(
      "render" + common + "--view front --technique BASE-IS --lfb linked-lists -o " + d + "r0.exr");
  const CliResult r1 = runCli("render" + common +
                              "--view front --eye 1.5,2.25,6.5 --target 0.25,0,0 --fov 40 "
                              "--technique BMA-RBS-L --lfb linearized -o " +
                              d + "r1.png --deep-out " + d + "rd1.exr");
  const CliResult r3 =
      runCli("render" + common +
             "--view top --technique BMA-IS --max-frags 3 --lfb linearized -o " + d + "r3.png");
  ASSERT_EQ(r0.exitCode, 0) << r0.output;
  ASSERT_EQ(r1.exitCode, 0) << r1.output;
  ASSERT_EQ(r3.exitCode, 0) << r3.output;
  EXPECT_TRUE(sameImage(readExr(d + "r0.exr"), readExr(d + "s0.exr"), "frame0"));
  EXPECT_TRUE(sameImage(readPng(d + "r1.png"), readPng(d + "s1.png"), "frame1"));
  EXPECT_TRUE(sameImage(readPng(d + "r3.png"), readPng(d + "s3.png"), "frame3"));
  EXPECT_EQ(fileBytes(d + "r1.png"), fileBytes(d + "s1.png"));
  // The deep image as `render --deep-out` writes it, to the byte.
  EXPECT_EQ(fileBytes(d + "rd1.exr"), fileBytes(d + "d1.exr"));
  EXPECT_GT(fileBytes(d + "d1.exr").size(), 1000u);
  // The overlay is `stats --dc-image`'s false colour, on the same scale (the frame's peak).
  const CliResult r4 = runCli("stats --scene tori --view top --size " + std::string(kSize) +
                              " -q --dc-image " + d + "r4.png");
  ASSERT_EQ(r4.exitCode, 0) << r4.output;
  EXPECT_TRUE(sameImage(readPng(d + "r4.png"), readPng(d + "s4.png"), "overlay"));
  // The window was made smaller: the frame followed it.
  const CliResult r5 = runCli("render --scene tori --backend " + backend +
                              " --size 64x48 -q --view top --technique BMA-IS -o " + d + "r5.png");
  ASSERT_EQ(r5.exitCode, 0) << r5.output;
  EXPECT_TRUE(sameImage(readPng(d + "r5.png"), readPng(d + "s5.png"), "resized"));
  // The frames differ from one another: the script did change the camera.
  EXPECT_NE(fileBytes(d + "s1.png"), fileBytes(d + "s3.png"));

  // The saved view is the scene format's, with the camera the script gave.
  const nlohmann::json v = nlohmann::json::parse(fileBytes(d + "v1.json"));
  EXPECT_EQ(v["eye"], nlohmann::json::array({1.5, 2.25, 6.5}));
  EXPECT_EQ(v["fov"], 40.0);
  EXPECT_TRUE(v.contains("near") && v.contains("far") && v.contains("up"));

  // The window screenshot is the window: its size, and the panel over the frame.
  const Image window = readPng(d + "w3.png");
  EXPECT_EQ(window.width, 96);
  EXPECT_EQ(window.height, 64);
  const util::PixelAgreement a = util::pixelAgreement(readPng(d + "s3.png"), window, 0.0f);
  EXPECT_LT(a.identical, a.pixels) << "the panel is missing from the window screenshot";
}

TEST(ViewerScripted, CpuScreenshotsAreRenderToTheBit) {
  checkScriptAgainstRender("cpu");
}

TEST(ViewerScripted, GlScreenshotsAreRenderToTheBit) {
  checkScriptAgainstRender("gl");
}

TEST(ViewerScripted, WithoutADisplayOneLineAndExit2) {
  const std::string cmd = std::string("env -u DISPLAY -u WAYLAND_DISPLAY ") + DEEPIMAGE_CLI +
                          " view --scene tori --frames 1 --exit 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[1024];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("display"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}

TEST(ViewerScripted, BadScriptIsRefusedBeforeAWindowOpens) {
  const auto dir = freshCliDir("ViewerScripted", "bad");
  std::ofstream(dir / "bad.json") << R"({"keyframes": [{"frame": 0, "set": {"lfb": "trees"}}]})";
  const std::string cmd = std::string("env -u DISPLAY ") + DEEPIMAGE_CLI +
                          " view --scene tori --script " + (dir / "bad.json").string() +
                          " --exit 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[1024];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("bad.json"), std::string::npos) << out;
  EXPECT_NE(out.find("trees"), std::string::npos) << out;
}

}  // namespace
}  // namespace deepimage::test
