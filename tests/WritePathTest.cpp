// The write path as it fails in use: outputs that are not regular files, two outputs on one
// file, a folder that cannot be written, a full disk, a signal in the middle of a large write.
// Whatever happens, the folder holds nothing half-written afterwards, temporary files included.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "CliRunner.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using deepimage::test::CliResult;
using deepimage::test::runCli;

fs::path freshDir(const std::string& name) {
  return deepimage::test::freshCliDir("writepath", name);
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s.empty() ? "(empty)" : s;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// A tmpfs mounted at `dir` for the test's life (root only); mounted() is false where the
// system refuses, and why() says why.
class ScopedTmpfs {
 public:
  ScopedTmpfs(const fs::path& dir, const std::string& options) : mDir(dir) {
    mMounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) == 0;
    if (!mMounted) mWhy = std::string("mount -t tmpfs failed: ") + std::strerror(errno);
  }
  ~ScopedTmpfs() {
    if (mMounted) ::umount2(mDir.c_str(), MNT_DETACH);
  }
  bool remountReadOnly() {
    return ::mount("tmpfs", mDir.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, nullptr) == 0;
  }
  bool mounted() const { return mMounted; }
  const std::string& why() const { return mWhy; }

 private:
  fs::path mDir;
  bool mMounted = false;
  std::string mWhy;
};

const std::string kRender = "render --scene planes -q --size 64x48";

TEST(WritePath, OutputsRefuseWhatIsNotARegularFile) {
  const fs::path dir = freshDir("kinds");
  ASSERT_EQ(::mkfifo((dir / "fifo.json").c_str(), 0600), 0);
  fs::create_directory(dir / "folder.json");
  spit(dir / "target.json", "keep me");
  fs::create_symlink(dir / "target.json", dir / "link.json");
  std::vector<std::string> outputs = {"fifo.json", "folder.json", "link.json"};
  // A device node of our own (the same as /dev/null), never the system's.
  if (::mknod((dir / "null.json").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0)
    outputs.push_back("null.json");
  for (const std::string& name : outputs) {
    const fs::path out = dir / name;
    const fs::file_type before = fs::symlink_status(out).type();
    const CliResult r = runCli(kRender + " --stats-json " + out.string());
    EXPECT_EQ(r.exitCode, 2) << name << "\n" << r.output;
    EXPECT_NE(r.output.find(out.string() + ": is a"), std::string::npos) << r.output;
    EXPECT_EQ(fs::symlink_status(out).type(), before) << name << " was replaced";
  }
  EXPECT_EQ(slurp(dir / "target.json"), "keep me");
  // Where the format is fixed, so is the extension.
  for (const std::string& args :
       {kRender + " --stats-json " + (dir / "stats.txt").string(),
        "stats --scene planes -q --size 16x12 --histogram " + (dir / "h.json").string(),
        kRender + " --deep-out " + (dir / "deep.png").string()}) {
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("extension"), std::string::npos) << r.output;
  }
  // Nothing new: no stray outputs, no temporary files.
  EXPECT_EQ(entries(dir).size(), outputs.size() + 1) << join(entries(dir));
}

TEST(WritePath, StandardStreamsPassThrough) {
  const CliResult r = runCli(kRender + " --stats-json /dev/stdout");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("\"memory_total_bytes\""), std::string::npos) << r.output;
  EXPECT_FALSE(fs::is_regular_file("/dev/stdout"));
}

TEST(WritePath, TwoOutputsOnOneFileOrAnOutputThatIsAnInputAreRefused) {
  const fs::path dir = freshDir("same");
  const std::string a = (dir / "a.exr").string();
  const std::string viaDots = (dir / "sub" / ".." / "a.exr").string();
  fs::create_directory(dir / "sub");
  for (const std::string& args : {kRender + " -o " + a + " --deep-out " + a,
                                  kRender + " -o " + a + " --deep-out " + viaDots}) {
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("name the same file"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(a));
  }
  // A deep file, then outputs onto it: by name, and through a hard link.
  const std::string deep = (dir / "deep.exr").string();
  ASSERT_EQ(runCli(kRender + " --deep-out " + deep).exitCode, 0);
  fs::create_hard_link(deep, dir / "linked.exr");
  const std::string before = slurp(deep);
  for (const std::string& args : {"stats -q --scene " + deep + " --dc-image " + deep,
                                  "flatten " + deep + " " + (dir / "linked.exr").string()}) {
    const CliResult r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("is also the input"), std::string::npos) << r.output;
  }
  EXPECT_EQ(slurp(deep), before);
}

// Rendering is done when these fail: the check before the work cannot see them coming.
TEST(WritePath, ReadOnlyFolderWritesNothingAndSaysWhy) {
  const fs::path dir = freshDir("readonly");
  std::string reason;
  std::unique_ptr<ScopedTmpfs> fs;
  if (geteuid() == 0) {
    // Root writes into any folder whatever its mode: a read-only mount is what stops it.
    fs = std::make_unique<ScopedTmpfs>(dir, "size=1m");
    if (!fs->mounted()) GTEST_SKIP() << fs->why() << " (needs CAP_SYS_ADMIN)";
    ASSERT_TRUE(fs->remountReadOnly()) << std::strerror(errno);
    reason = "Read-only file system";
  } else {
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
    reason = "Permission denied";
  }
  for (const std::string option :
       {"-o out.png", "-o out.exr", "--deep-out deep.exr", "--stats-json stats.json"}) {
    const std::string file = option.substr(option.find(' ') + 1);
    const CliResult r =
        runCli(kRender + " " + option.substr(0, option.find(' ') + 1) + (dir / file).string());
    EXPECT_EQ(r.exitCode, 2) << option << "\n" << r.output;
    EXPECT_NE(r.output.find((dir / file).string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(reason), std::string::npos) << r.output;
  }
  EXPECT_EQ(join(entries(dir)), "(empty)");
  if (geteuid() != 0) fs::permissions(dir, fs::perms::owner_all);
}

TEST(WritePath, FullDiskWritesNothingAndSaysWhy) {
  const fs::path dir = freshDir("full");
  ScopedTmpfs tmpfs(dir, "size=96k");
  if (!tmpfs.mounted()) GTEST_SKIP() << tmpfs.why() << " (needs root or CAP_SYS_ADMIN)";
  // The deep file is larger than the disk; the others meet a disk that a filler has left full
  // (a page freed again for the PNG: its header fits, its rows do not).
  struct Case {
    std::string args;
    std::string file;
    bool fill;
    size_t leave;  // bytes freed again after filling
  } cases[] = {{"render --scene grids -q --size 160x120 --deep-out", "deep.exr", false, 0},
               {"render --scene grids -q --size 320x240 -o", "big.exr", true, 0},
               {"render --scene hairball -q --size 640x480 -o", "big.png", true, 4096},
               {kRender + " --stats-json", "stats.json", true, 0}};
  for (const Case& c : cases) {
    if (c.fill) {
      // Fill the disk: write until it refuses, then free `leave` bytes.
      std::ofstream filler(dir / "filler", std::ios::binary);
      const std::string block(4096, 'x');
      while (filler.write(block.data(), block.size())) {
      }
      filler.close();
      fs::resize_file(dir / "filler", fs::file_size(dir / "filler") - c.leave);
    }
    const CliResult r = runCli(c.args + " " + (dir / c.file).string());
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find((dir / c.file).string()), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
    std::error_code ec;
    fs::remove(dir / "filler", ec);
    EXPECT_EQ(join(entries(dir)), "(empty)") << c.file;
  }
}

pid_t spawnCli(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::string cli = DEEPIMAGE_CLI;
  argv.push_back(cli.data());
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], nullptr, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

TEST(WritePath, SignalDuringALargeDeepWriteLeavesNoTempFile) {
  for (int sig : {SIGINT, SIGTERM}) {
    const fs::path dir = freshDir("signal" + std::to_string(sig));
    const fs::path deep = dir / "big.exr";
    const pid_t pid = spawnCli(
        {"render", "--scene", "grids", "-q", "--size", "1024x768", "--deep-out", deep.string()});
    ASSERT_GT(pid, 0);
    // The temporary file appears when the write begins; signal the process then.
    bool seen = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!seen && std::chrono::steady_clock::now() < deadline) {
      for (const std::string& name : entries(dir)) seen = seen || name.find(".tmp") != name.npos;
      if (!seen) std::this_thread::sleep_for(std::chrono::microseconds(500));
      int status = 0;
      if (!seen && waitpid(pid, &status, WNOHANG) == pid) break;  // finished: too fast to catch
    }
    ASSERT_TRUE(seen) << "the write finished before it could be interrupted";
    kill(pid, sig);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig)
        << "ended by the signal, as an interrupted program does (status " << status << ")";
    EXPECT_EQ(join(entries(dir)), "(empty)") << "signal " << sig;
  }
}

TEST(WritePath, StaleTempFilesOfTheSameOutputAreRemoved) {
  const fs::path dir = freshDir("stale");
  // A PID that has ended: a child that has been waited for.
  const pid_t gone = fork();
  if (gone == 0) _exit(0);
  ASSERT_GT(gone, 0);
  waitpid(gone, nullptr, 0);
  const fs::path stale = dir / (".out.png.tmp" + std::to_string(gone));
  const fs::path other = dir / (".other.png.tmp" + std::to_string(gone));
  spit(stale, "left by a killed run");
  spit(other, "another output's");
  const CliResult r = runCli(kRender + " -o " + (dir / "out.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(other)) << "only the temporary files of the output written are removed";
  EXPECT_TRUE(fs::is_regular_file(dir / "out.png"));
}

}  // namespace
