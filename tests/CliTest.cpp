// The command line as a user meets it: help, exit codes, clear errors, no partial files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "deepimage/ImageIO.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int exitCode;
  std::string output;  // stdout and stderr
};

Result run(const std::string& args) {
  const std::string cmd = std::string(DEEPIMAGE_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  Result r{-1, ""};
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("deepimage-cli-" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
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

TEST(Cli, ScenesListsTheThesisSet) {
  const Result r = run("scenes --names");
  ASSERT_EQ(r.exitCode, 0);
  for (const char* name : {"grids", "planes", "tori", "hairball", "smoke", "fence",
                           "powerplant", "atrium", "dragon", "bunny"})
    EXPECT_NE(r.output.find(name), std::string::npos) << name;
}

}  // namespace
