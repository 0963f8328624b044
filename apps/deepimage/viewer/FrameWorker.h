#pragma once
// Runs the viewer's frames on a thread of their own, so that a long frame (a large CPU capture,
// a first GL frame compiling its shaders) never freezes the window: the window shows the last
// finished frame and that one is in flight. The backends are created on this thread too: the
// GL backend's headless EGL context is current here, the window's context on the main thread.
#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "ViewerSettings.h"
#include "deepimage/Backend.h"
#include "deepimage/Camera.h"
#include "deepimage/Scene.h"
#include "util/Timing.h"

namespace deepimage::viewer {

struct FrameRequest {
  uint64_t serial = 0;
  ViewerSettings settings;
  Camera camera;
  int width = 0;
  int height = 0;
  std::string deepOut;  // also write the capture as `render --deep-out` does
};

struct FrameResult {
  FrameRequest request;
  std::string error;  // the frame did not render: why (a setting the backend refuses)
  Frame frame;
  Image overlay;  // the depth-complexity false colour, with settings.overlay
  std::vector<std::pair<std::string, double>> stages;  // labelled as `render --stats` labels them
  std::string device;
  std::string describe;
  double frameMs = 0.0;  // capture + resolve, as the backend times them (bench's frame)
  double wallMs = 0.0;   // the worker's wall time for the whole frame
  uint32_t peakDepth = 0;
  bool wroteDeep = false;
};

class FrameWorker {
 public:
  // wake is called (from the worker) when a frame finishes: glfwPostEmptyEvent.
  FrameWorker(const Scene& scene, std::function<void()> wake);
  ~FrameWorker();
  FrameWorker(const FrameWorker&) = delete;
  FrameWorker& operator=(const FrameWorker&) = delete;

  bool busy() const { return mBusy.load(); }
  // Starts a frame; only when not busy.
  void submit(FrameRequest request);
  // The finished frame, once.
  std::optional<FrameResult> take();
  // How long the frame in flight has run, and the fraction of its capture done.
  double inFlightMs() const;
  float captureProgress() const { return mProgress.load(); }

 private:
  void loop();
  FrameResult render(const FrameRequest& request);

  const Scene& mScene;
  std::function<void()> mWake;
  std::unique_ptr<Backend> mBackends[size_t(BackendKind::Count)];
  mutable std::mutex mMutex;
  std::condition_variable mCv;
  std::optional<FrameRequest> mRequest;
  std::optional<FrameResult> mResult;
  util::Clock::time_point mStarted;
  std::atomic<bool> mBusy{false};
  std::atomic<float> mProgress{0.0f};
  bool mStop = false;
  std::thread mThread;
};

}  // namespace deepimage::viewer
