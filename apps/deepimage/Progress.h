#pragma once
// A progress line on stderr for work that takes more than a moment. A watcher thread stays
// silent for the first second and a half, so quick commands print nothing; after that it
// redraws one line in a terminal, or prints a line every few seconds into a log.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

namespace deepimage::cli {

class Progress {
 public:
  explicit Progress(bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Starts a stage; fraction < 0 means unknown.
  void stage(const std::string& label);
  void fraction(double f) { mFraction.store(f, std::memory_order_relaxed); }
  void done();  // clears the line

 private:
  void run();

  bool mEnabled;
  bool mTerminal;
  std::atomic<double> mFraction{-1.0};
  std::mutex mMutex;
  std::condition_variable mWake;
  std::string mLabel;
  bool mStop = false;
  bool mDrawn = false;
  std::thread mThread;
};

}  // namespace deepimage::cli
