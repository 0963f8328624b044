// The command line against input made to hurt it (issue 15's probe): files that never end, a
// terminal's control codes in a file, numbers past the float range, budgets that mean nothing,
// scene files that reach out of their folder. Each is a clear one-line error and exit 2.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "CliRunner.h"

namespace {

namespace fs = std::filesystem;
using deepimage::test::CliResult;
using deepimage::test::runCli;

fs::path freshDir(const std::string& name) {
  return deepimage::test::freshCliDir("hostile", name);
}

fs::path spit(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// A shell command line as it is, stdout and stderr together (runCli puts the binary first).
CliResult runShell(const std::string& command) {
  CliResult r{-1, ""};
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// The first line of the report that says how many fragments there were.
std::string fragmentsLine(const std::string& output) {
  const size_t at = output.find("fragments: ");
  return at == std::string::npos ? "" : output.substr(at, output.find('\n', at) - at);
}

TEST(Hostile, MaxMemoryRefusesBudgetsThatMeanNothing) {
  for (const char* value : {"0.1", "0.5B", "inf", "1e30G", "nan", "-1M", "0"}) {
    const CliResult r =
        runCli(std::string("render --scene planes -q --size 32x24 --max-memory ") + value);
    EXPECT_EQ(r.exitCode, 2) << value << "\n" << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << value << "\n" << r.output;
  }
  // A small budget is reported in its own unit, not as "0.0 MiB".
  const CliResult r = runCli("render --scene planes -q --size 32x24 --max-memory 1K");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("budget of 1.0 KiB"), std::string::npos) << r.output;
}

TEST(Hostile, EarlyExitNanIsRefused) {
  const CliResult r = runCli(
      "render --scene planes -q --size 32x24 --composite under "
      "--early-exit nan");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--early-exit"), std::string::npos) << r.output;
}

TEST(Hostile, NumbersOutOfRangeNameTheFileAndTheKey) {
  const fs::path dir = freshDir("range");
  spit(dir / "tri.obj", kTriangle);
  const fs::path scene =
      spit(dir / "bg.json", R"({"background": [1e999, 0, 0], "objects": [{"mesh": "tri.obj"}]})");
  CliResult r = runCli("render -q --size 16x12 --scene " + scene.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find(scene.string() + ": background[0]: number out of range"),
            std::string::npos)
      << r.output;
  // A transform of finite numbers whose product is not finite.
  const fs::path big = spit(dir / "big.json", R"({"objects": [{"mesh": "tri.obj",
      "transform": {"scale": 3e38, "translate": [3e38, 3e38, 3e38]}}]})");
  r = runCli("render -q --size 16x12 --scene " + big.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find(big.string() + ": objects[0].transform: "), std::string::npos)
      << r.output;
  // glTF: an accessor's bound too large for a double.
  const fs::path gltf = spit(dir / "max.gltf", R"({"asset": {"version": "2.0"},
      "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3",
                     "max": [1e999, 1, 0], "min": [0, 0, 0]}]})");
  r = runCli("render -q --size 16x12 --scene " + gltf.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find(gltf.string() + ": \"max\": a number out of range"), std::string::npos)
      << r.output;
}

TEST(Hostile, ControlCharactersFromFilesAreEscapedAndLongInputIsCut) {
  const fs::path dir = freshDir("escape");
  const fs::path obj =
      spit(dir / "title.obj", std::string(kTriangle) + "\x1b]0;PWNED\x07\x1b[2J 1 2\n");
  CliResult r = runCli("render -q --size 16x12 --scene " + obj.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find('\x07'), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\\x1b]0;PWNED\\x07"), std::string::npos) << r.output;
  // A name of 100 KB gives a line, not pages.
  r = runCli("render -q --scene " + std::string(100000, 'a') + ".obj");
  EXPECT_EQ(r.exitCode, 2) << r.output.substr(0, 200);
  EXPECT_LT(r.output.size(), 2000u);
  EXPECT_NE(r.output.find("..."), std::string::npos) << r.output;
}

TEST(Hostile, FifosAreNeverReadAsInputs) {
  const fs::path dir = freshDir("fifo");
  const auto fifo = [&](const std::string& name) {
    fs::create_directories((dir / name).parent_path());
    EXPECT_EQ(::mkfifo((dir / name).c_str(), 0600), 0) << name;
    return dir / name;
  };
  spit(dir / "tri.obj", kTriangle);
  const fs::path scene = fifo("scene.json");
  fifo("tex.png");
  const fs::path textured = spit(dir / "textured.json", R"({
      "materials": [{"name": "m", "texture": "tex.png"}],
      "objects": [{"mesh": "tri.obj", "material": "m"}]})");
  fifo("lib.mtl");
  const fs::path obj = spit(dir / "mtl.obj", std::string("mtllib lib.mtl\n") + kTriangle);
  fifo("buffer.bin");
  const fs::path gltf = spit(dir / "buffer.gltf", R"({"asset": {"version": "2.0"},
      "buffers": [{"byteLength": 36, "uri": "buffer.bin"}]})");
  // `timeout`: today's reader would wait for a writer forever.
  for (const fs::path& input : {scene, textured, obj, gltf}) {
    const CliResult r = runShell("timeout 20 " + std::string(DEEPIMAGE_CLI) +
                                 " render -q --size 16x12 --scene " + input.string());
    EXPECT_EQ(r.exitCode, 2) << input << "\n" << r.output;
    EXPECT_NE(r.output.find("not a regular file"), std::string::npos) << r.output;
  }
}

TEST(Hostile, MaterialLibraryThatIsAFolderIsNamed) {
  const fs::path dir = freshDir("mtldir");
  fs::create_directories(dir / "mats.mtl");
  const fs::path obj = spit(dir / "m.obj", std::string("mtllib mats.mtl\n") + kTriangle);
  const CliResult r = runCli("render -q --size 16x12 --scene " + obj.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "mats.mtl").string() + ": is a directory"), std::string::npos)
      << r.output;
}

TEST(Hostile, OutOfMemoryIsExitTwoWithAHint) {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer reserves terabytes of address space at start: no ulimit -v run can start.
  GTEST_SKIP() << "an address-space limit cannot be set under AddressSanitizer";
#endif
  // 700 MB of address space: the 1 GiB count table of a 16384x16384 render does not fit.
  const CliResult r = runShell("bash -c 'ulimit -v 700000; exec " + std::string(DEEPIMAGE_CLI) +
                               " render -q --threads 1 --scene grids --size 16384x16384'");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("out of memory"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--max-memory"), std::string::npos) << r.output;
}

TEST(Hostile, SceneFilesCannotReachOutOfTheirFolderUnlessAllowed) {
  const fs::path dir = freshDir("outside");
  spit(dir / "shared/tri.obj", kTriangle);
  spit(dir / "secret.bin", std::string(36, '\0'));
  const fs::path relative =
      spit(dir / "scenes/rel.json", R"({"objects": [{"mesh": "../shared/tri.obj"}]})");
  const fs::path absolute =
      spit(dir / "scenes/abs.json",
           R"({"objects": [{"mesh": ")" + (dir / "shared/tri.obj").string() + R"("}]})");
  const fs::path gltf = spit(dir / "scenes/buffer.gltf", R"({"asset": {"version": "2.0"},
      "buffers": [{"byteLength": 36, "uri": "../secret.bin"}]})");
  for (const fs::path& scene : {relative, absolute, gltf}) {
    const CliResult r = runCli("render -q --size 16x12 --scene " + scene.string());
    EXPECT_EQ(r.exitCode, 2) << scene << "\n" << r.output;
    EXPECT_NE(r.output.find(scene.string() + ": "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("outside the scene file's folder"), std::string::npos) << r.output;
  }
  // Allowed, by the option or the environment: the two JSON scenes render the same triangle.
  for (const fs::path& scene : {relative, absolute}) {
    CliResult r = runCli("render -q --size 16x12 --allow-outside-paths --scene " + scene.string());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(fragmentsLine(r.output), "") << r.output;
    setenv("DEEPIMAGE_ALLOW_OUTSIDE_PATHS", "1", 1);  // each test runs in its own process
    r = runCli("render -q --size 16x12 --scene " + scene.string());
    unsetenv("DEEPIMAGE_ALLOW_OUTSIDE_PATHS");
    EXPECT_EQ(r.exitCode, 0) << r.output;
  }
  // Inside the folder (a subfolder included) needs nothing.
  const fs::path inside = spit(dir / "shared/in.json", R"({"objects": [{"mesh": "./tri.obj"}]})");
  EXPECT_EQ(runCli("render -q --size 16x12 --scene " + inside.string()).exitCode, 0);
}

TEST(Hostile, TinyAndHugeMeshesAreFramed) {
  const fs::path dir = freshDir("framing");
  const fs::path tiny = spit(dir / "tiny.obj", "v 0 0 0\nv 3e-5 0 0\nv 0 3e-5 0\nf 1 2 3\n");
  const fs::path huge = spit(dir / "huge.obj",
                             "v 1e19 1e19 1e19\nv 3e19 1e19 1e19\n"
                             "v 1e19 3e19 1e19\nf 1 2 3\n");
  for (const fs::path& mesh : {tiny, huge}) {
    const CliResult r = runCli("render -q --size 64x48 --scene " + mesh.string());
    EXPECT_EQ(r.exitCode, 0) << r.output;
    const std::string line = fragmentsLine(r.output);
    EXPECT_NE(line, "") << r.output;
    EXPECT_EQ(line.find("fragments: 0 total"), std::string::npos) << mesh << ": " << line;
    EXPECT_EQ(r.output.find("warning: no fragments"), std::string::npos) << r.output;
  }
}

TEST(Hostile, ARenderOfNothingWarns) {
  const fs::path dir = freshDir("nothing");
  spit(dir / "tri.obj", kTriangle);
  const fs::path scene = spit(dir / "away.json", R"({"objects": [{"mesh": "tri.obj"}],
      "views": [{"eye": [0, 0, 5], "target": [0, 0, 10], "near": 0.1, "far": 100}]})");
  const CliResult r = runCli("render -q --size 16x12 --scene " + scene.string());
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("fragments: 0 total"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("warning: no fragments"), std::string::npos) << r.output;
}

}  // namespace
