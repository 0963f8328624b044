#pragma once
// Runs the deepimage binary the way a user does, capturing what it prints and its exit code.
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace deepimage::test {

struct CliResult {
  int exitCode;
  std::string output;  // stdout and stderr
};

inline CliResult runCli(const std::string& args) {
  const std::string cmd = std::string(DEEPIMAGE_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  CliResult r{-1, ""};
  if (!pipe) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// A scratch folder per test binary run, named after the suite.
inline std::filesystem::path cliTempDir(const std::string& suite) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("deepimage-" + suite + "-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// An empty folder `name` in the suite's scratch folder, for one test.
inline std::filesystem::path freshCliDir(const std::string& suite, const std::string& name) {
  const auto dir = cliTempDir(suite) / name;
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace deepimage::test
