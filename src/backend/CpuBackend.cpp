// The CPU backend: the rasterizer captures into one of the five LFB layouts and resolveLfb
// resolves it. The LFB and the rasterizer's buffers stay from frame to frame, as a renderer
// keeps them (linked lists also keep their last fragment count as the next prediction).
#include "backend/Backends.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"
#include "util/Timing.h"

namespace deepimage::backend {
namespace {

bool sameLfbOptions(const LfbOptions& a, const LfbOptions& b) {
  return a.bruteForceLayers == b.bruteForceLayers && a.pageSize == b.pageSize &&
         a.predictedFragments == b.predictedFragments && a.maxMemoryBytes == b.maxMemoryBytes;
}

class CpuBackend final : public Backend {
 public:
  BackendKind kind() const override { return BackendKind::Cpu; }

  std::string describe(const FrameOptions& o) const override {
    const int threads = workerThreadCount(o.threads);
    return std::to_string(threads) + (threads == 1 ? " thread, " : " threads, ") +
           toString(o.layout) + " LFB, " + techniqueName(o);
  }

  void capture(const Scene& scene, const View& view, const FrameOptions& o, Frame& frame) override {
    check(o);
    if (!mLfb || mLfb->layout() != o.layout || !sameLfbOptions(mLfbOptions, o.lfb)) {
      mLfb = makeLfb(o.layout, o.lfb);
      mLfbOptions = o.lfb;
    }
    mLfb->setGeometryCapture(o.captureGeometry);
    const RasterOptions raster{.width = o.width,
                               .height = o.height,
                               .threads = o.threads,
                               .cull = o.cull,
                               .shading = o.shading,
                               .timeShading = o.timeShading,
                               .progress = o.progress,
                               .workspace = mWorkspace};
    frame.stages.clear();
    frame.resolve = {};
    const auto start = util::Clock::now();
    frame.lfb = captureLfb(*mLfb, scene, view, raster);
    frame.captureMs = util::msSince(start);
    appendStages(frame.stages, StagePhase::Capture, frame.lfb.stages);
    frame.counts = o.readCounts ? pixelCounts(*mLfb) : std::vector<uint32_t>{};
  }

  void resolve(glm::vec4 background, const FrameOptions& o, Frame& frame) override {
    if (!mLfb) throw Error("resolve before any capture");
    if (o.approx) {  // the fragments in arrival order, as the linearized LFB keeps them
      frame.resolve = {};
      const auto start = util::Clock::now();
      frame.image = resolveApprox(mLfb->toDeepImage(), background, *o.approx);
      frame.resolveMs = util::msSince(start);
      frame.stages.push_back({StagePhase::Resolve, std::string(stage::kApproximateResolve),
                              frame.resolveMs});
      return;
    }
    ResolveOptions ro = o.resolve;
    ro.threads = o.threads;
    frame.resolve = {};
    resolveLfb(*mLfb, background, ro, frame.image, &frame.resolve);
    frame.resolveMs = frame.resolve.totalMs();
    appendStages(frame.stages, StagePhase::Resolve, frame.resolve.stages);
  }

  DeepImage readDeepImage(const FrameOptions&) override {
    if (!mLfb) throw Error("no capture to read a deep image from");
    return mLfb->toDeepImage();
  }
  DeepImage readGeometricDeepImage(const FrameOptions& o, std::vector<uint32_t>& normals) override {
    if (!mLfb) return readDeepImage(o);
    normals.clear();
    return mLfb->toDeepImage(normals);
  }

 private:
  std::unique_ptr<Lfb> mLfb;
  LfbOptions mLfbOptions;
  std::shared_ptr<RasterWorkspace> mWorkspace = makeRasterWorkspace();
};

}  // namespace

void checkCpuOptions(const FrameOptions& o) {
  checkImageSize(o.width, o.height);
  checkEarlyExit(o.resolve);
  if (o.approx && o.layout != LfbLayout::Linearized)
    throw Error("--technique " + o.approx->name() +
                " reads fragments in arrival order, which only --lfb linearized keeps");
}

std::unique_ptr<Backend> makeCpuBackend() {
  return std::make_unique<CpuBackend>();
}

}  // namespace deepimage::backend
