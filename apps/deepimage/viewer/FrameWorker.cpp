#include "FrameWorker.h"

#include <algorithm>

#include "deepimage/DeepExr.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"

namespace deepimage::viewer {

FrameWorker::FrameWorker(const Scene& scene, std::function<void()> wake)
    : mScene(scene), mWake(std::move(wake)), mThread([this] { loop(); }) {}

FrameWorker::~FrameWorker() {
  {
    std::lock_guard lock(mMutex);
    mStop = true;
  }
  mCv.notify_all();
  mThread.join();
}

void FrameWorker::submit(FrameRequest request) {
  {
    std::lock_guard lock(mMutex);
    if (mBusy.load()) throw Error("viewer: a frame is already in flight");
    mRequest = std::move(request);
    mStarted = util::Clock::now();
    mProgress = 0.0f;
    mBusy = true;
  }
  mCv.notify_all();
}

std::optional<FrameResult> FrameWorker::take() {
  std::lock_guard lock(mMutex);
  std::optional<FrameResult> result = std::move(mResult);
  mResult.reset();
  return result;
}

double FrameWorker::inFlightMs() const {
  std::lock_guard lock(mMutex);
  return mBusy.load() ? util::msSince(mStarted) : 0.0;
}

void FrameWorker::loop() {
  for (;;) {
    FrameRequest request;
    {
      std::unique_lock lock(mMutex);
      mCv.wait(lock, [this] { return mStop || mRequest.has_value(); });
      if (mStop) break;
      request = std::move(*mRequest);
      mRequest.reset();
    }
    FrameResult result = render(request);
    {
      std::lock_guard lock(mMutex);
      mResult = std::move(result);
      mBusy = false;
    }
    if (mWake) mWake();
  }
  // The GL backend's context belongs to this thread: it goes with it.
  for (auto& backend : mBackends) backend.reset();
}

FrameResult FrameWorker::render(const FrameRequest& request) {
  FrameResult r;
  r.request = request;
  const auto start = util::Clock::now();
  try {
    FrameOptions options = frameOptions(request.settings, request.width, request.height);
    options.keepDeepImage = options.captureGeometry = !request.deepOut.empty();
    options.progress = [this](double f) { mProgress = float(f); };
    std::unique_ptr<Backend>& backend = mBackends[size_t(request.settings.backend)];
    if (!backend) backend = makeBackend(request.settings.backend);
    backend->check(options);
    const View view{"viewer", request.camera, std::nullopt};
    backend->capture(mScene, view, options, r.frame);
    if (!request.deepOut.empty()) {
      // Before the resolve, as render does: RBS-G sorts the LFB in place.
      std::vector<uint32_t> normals;
      const DeepImage deep = backend->readGeometricDeepImage(options, normals);
      writeDeepExr(request.deepOut, deep, DeepExrGeometry{normals, &view.camera});
      r.wroteDeep = true;
    }
    backend->resolve(mScene.background, options, r.frame);
    for (const FrameStage& s : r.frame.stages) r.stages.emplace_back(backend->stageLabel(s), s.ms);
    r.frameMs = r.frame.captureMs + r.frame.resolveMs;
    r.device = backend->device();
    r.describe = backend->describe(options);
    for (uint32_t n : r.frame.counts) r.peakDepth = std::max(r.peakDepth, n);
    if (request.settings.overlay && !r.frame.counts.empty())
      r.overlay = depthComplexityImage(r.frame.counts, request.width, request.height,
                                       request.settings.overlayScale);
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  r.wallMs = util::msSince(start);
  return r;
}

}  // namespace deepimage::viewer
