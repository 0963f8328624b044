#include "Progress.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>

namespace deepimage::cli {

using namespace std::chrono_literals;

Progress::Progress(bool enabled) : mEnabled(enabled), mTerminal(isatty(STDERR_FILENO) != 0) {
  if (mEnabled) mThread = std::thread([this] { run(); });
}

Progress::~Progress() {
  done();
}

void Progress::stage(const std::string& label) {
  std::lock_guard lock(mMutex);
  mLabel = label;
  mFraction.store(-1.0);
}

void Progress::done() {
  {
    std::lock_guard lock(mMutex);
    if (mStop) return;
    mStop = true;
  }
  mWake.notify_all();
  if (mThread.joinable()) mThread.join();
  if (mDrawn && mTerminal) std::fprintf(stderr, "\r\033[K");
}

void Progress::run() {
  const auto start = std::chrono::steady_clock::now();
  std::unique_lock lock(mMutex);
  if (mWake.wait_for(lock, 1500ms, [this] { return mStop; })) return;
  auto lastLine = std::chrono::steady_clock::now() - 1h;
  while (!mStop) {
    const double f = mFraction.load();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    char percent[16] = "";
    if (f >= 0.0) std::snprintf(percent, sizeof percent, " %3d%%", int(f * 100.0));
    if (mTerminal) {
      std::fprintf(stderr, "\r\033[K%s%s  (%.0f s)", mLabel.c_str(), percent, seconds);
      mDrawn = true;
    } else if (std::chrono::steady_clock::now() - lastLine >= 5s) {
      std::fprintf(stderr, "... %s%s (%.0f s)\n", mLabel.c_str(), percent, seconds);
      lastLine = std::chrono::steady_clock::now();
    }
    std::fflush(stderr);
    mWake.wait_for(lock, mTerminal ? 200ms : 1000ms, [this] { return mStop; });
  }
}

}  // namespace deepimage::cli
