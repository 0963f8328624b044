#include "deepimage/AtomicFile.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstring>
#include <mutex>
#include <system_error>

#include "deepimage/Error.h"

namespace deepimage::io {

namespace fs = std::filesystem;

namespace {

// Temporary files of the writes in flight, for the signal handler: fixed slots of plain
// characters, so that the handler reads them without allocating or locking.
constexpr int kSlots = 16;
char gTempPaths[kSlots][PATH_MAX];
std::atomic<bool> gTempUsed[kSlots];
std::mutex gSlotMutex;

int registerTemp(const fs::path& temp) {
  const std::string abs = fs::absolute(temp).string();
  if (abs.size() >= PATH_MAX) return -1;
  std::lock_guard lock(gSlotMutex);
  for (int i = 0; i < kSlots; ++i) {
    if (gTempUsed[i].load()) continue;
    std::memcpy(gTempPaths[i], abs.c_str(), abs.size() + 1);
    gTempUsed[i].store(true);
    return i;
  }
  return -1;  // more writes in flight than slots: that one is not removed on a signal
}

void unregisterTemp(int slot) {
  if (slot >= 0) gTempUsed[slot].store(false);
}

extern "C" void removeTempsAndReraise(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (gTempUsed[i].load()) unlink(gTempPaths[i]);
  signal(sig, SIG_DFL);
  raise(sig);
}

// Removes ".NAME.tmpPID" files beside the output whose process no longer runs: what a killed
// (SIGKILL) or crashed earlier run left behind.
void removeStaleTemps(const fs::path& parent, const std::string& prefix) {
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto pid = static_cast<pid_t>(std::stol(digits));
    if (pid == getpid() || (kill(pid, 0) != 0 && errno == ESRCH)) {
      std::error_code ignored;
      if (it->is_regular_file(ignored) || it->is_symlink(ignored)) fs::remove(it->path(), ignored);
    }
  }
}

}  // namespace

std::string systemReason(const std::string& fallback) {
  const int e = errno;
  return e ? std::string(std::strerror(e)) : fallback;
}

bool isPassThroughOutput(const fs::path& path) {
  const std::string p = path.lexically_normal().string();
  return p == "/dev/stdout" || p == "/dev/stderr" || p == "/dev/fd/1" || p == "/dev/fd/2";
}

void checkOutputPath(const fs::path& path, const std::string& extension) {
  const std::string name = path.string();
  if (name.empty()) throw Error("an empty output path");
  if (isPassThroughOutput(path)) return;
  if (!extension.empty() && path.extension() != extension)
    throw FileError(name, "this output is written as " + extension.substr(1) + ": use the " +
                              extension + " extension");
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw FileError(name, "the folder " + printable(parent.string()) + " does not exist");
  const fs::file_status st = fs::symlink_status(path, ec);
  if (ec || st.type() == fs::file_type::not_found || st.type() == fs::file_type::regular) return;
  const char* what = st.type() == fs::file_type::directory   ? "a directory"
                     : st.type() == fs::file_type::symlink   ? "a symbolic link"
                     : st.type() == fs::file_type::character ? "a device"
                     : st.type() == fs::file_type::block     ? "a device"
                     : st.type() == fs::file_type::fifo      ? "a FIFO"
                     : st.type() == fs::file_type::socket    ? "a socket"
                                                             : "not a regular file";
  throw FileError(name, std::string("is ") + what +
                            "; an output replaces only a regular file (give another path, or "
                            "the link's target; /dev/stdout and /dev/stderr pass through)");
}

void writeAtomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  checkOutputPath(path);
  if (isPassThroughOutput(path)) {
    write(path);
    return;
  }
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  // A hidden name in the same folder, so the final rename stays on one file system.
  const std::string prefix = "." + path.filename().string() + ".tmp";
  removeStaleTemps(parent, prefix);
  const fs::path temp = parent / (prefix + std::to_string(getpid()));
  // Created here, exclusively and without following a link planted at the name, so the writer
  // opens (and truncates) a file of ours; and a folder we cannot write is reported once, here.
  std::error_code ignored;
  fs::remove(temp, ignored);
  // Registered before it exists, so that no moment has the file on disk and unknown to the
  // signal handler.
  const int slot = registerTemp(temp);
  errno = 0;
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) {
    const std::string reason = systemReason("cannot create a file");
    unregisterTemp(slot);
    throw FileError(path.string(), "cannot write in " + printable(parent.string()) + ": " + reason);
  }
  ::close(fd);
  try {
    write(temp);
    checkOutputPath(path);  // again: something may have appeared at the path meanwhile
    std::error_code ec;
    fs::rename(temp, path, ec);
    if (ec) throw FileError(path.string(), "cannot write: " + ec.message());
  } catch (...) {
    fs::remove(temp, ignored);
    unregisterTemp(slot);
    throw;
  }
  unregisterTemp(slot);
}

void removeTempFilesOnSignal() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // nohup and background jobs keep ignoring it
    struct sigaction sa {};
    sa.sa_handler = removeTempsAndReraise;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(sig, &sa, nullptr);
  }
}

}  // namespace deepimage::io
