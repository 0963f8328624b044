// The Embree peer behind the seam: include/deepimage/EmbreeRenderer.h's public API. Its render
// traces, shades, sorts and composites in one pass over tiles, so capture() does the whole
// frame and resolve() hands over the image; the sort and composite are the resolve's stages.
// The BVH is built afresh for every capture, as a renderer of a changing scene builds one every
// frame, unless FrameOptions::reuseBvh asks for a static scene's: built once, traced again.
#include <cstdio>

#include "backend/Backends.h"
#include "deepimage/Error.h"

namespace deepimage::backend {
namespace {

class EmbreeBackend final : public Backend {
 public:
  BackendKind kind() const override { return BackendKind::Embree; }

  std::string describe(const FrameOptions& o) const override {
    const int threads = workerThreadCount(o.threads);
    return std::to_string(threads) + (threads == 1 ? " thread, " : " threads, ") +
           "Embree peer (BVH build quality " + toString(o.bvhQuality) + ")";
  }

  std::string timingNote(const Frame& frame) const override {
    if (!frame.embree) return "";
    char line[256];
    std::snprintf(line, sizeof line,
                  "embree frame: %.1f ms wall for trace, shade, sort and composite over %d "
                  "worker%s (stage times are worker time / workers); the BVH build is apart",
                  frame.embree->renderMs, frame.embree->workers,
                  frame.embree->workers == 1 ? "" : "s");
    return line;
  }

  void capture(const Scene& scene, const View& view, const FrameOptions& o, Frame& frame) override {
    check(o);
    const EmbreeOptions eo{.width = o.width,
                           .height = o.height,
                           .threads = o.threads,
                           .shading = o.shading,
                           .cull = o.cull,
                           .op = o.resolve.op,
                           .earlyExitVisibility = o.resolve.earlyExitVisibility,
                           .buildQuality = o.bvhQuality,
                           .keepDeepImage = o.keepDeepImage,
                           .progress = o.progress};
    const bool reuse = o.reuseBvh && mBvh && mBvhScene == &scene &&
                       mBvhInstances == scene.instances.size() && mBvhQuality == o.bvhQuality &&
                       mBvhThreads == o.threads;
    if (!reuse) {
      mBvh.reset();  // one BVH in memory at a time
      mBvh = std::make_unique<EmbreeScene>(scene, o.bvhQuality, o.threads);
      mBvhScene = &scene;
      mBvhInstances = scene.instances.size();
      mBvhQuality = o.bvhQuality;
      mBvhThreads = o.threads;
    }
    mResult = mBvh->render(view, eo);
    if (!o.reuseBvh) mBvh.reset();
    const EmbreeStats& s = mResult.stats;
    frame.stages.clear();
    if (!reuse)
      frame.stages.push_back({StagePhase::Build, std::string(stage::kBuildBvh), s.buildMs});
    frame.stages.insert(frame.stages.end(),
                        {{StagePhase::Capture, std::string(stage::kTrace), s.traceMs},
                         {StagePhase::Capture, std::string(stage::kShade), s.shadeMs},
                         {StagePhase::Resolve, std::string(stage::kSort), s.sortMs},
                         {StagePhase::Resolve, std::string(stage::kComposite), s.compositeMs}});
    frame.lfb = {};
    frame.lfb.fragments = s.totalHits;
    frame.resolve = {};
    frame.resolve.peak = s.maxHitsPerPixel;
    frame.embree = s;
    frame.resolveMs = s.sortMs + s.compositeMs;
    frame.captureMs = (reuse ? 0.0 : s.buildMs) + s.renderMs - frame.resolveMs;
    frame.counts = o.readCounts ? mResult.hitCounts : std::vector<uint32_t>{};
  }

  void resolve(glm::vec4, const FrameOptions&, Frame& frame) override {
    frame.image = mResult.image;
  }

  DeepImage readDeepImage(const FrameOptions&) override {
    if (!mResult.deep)
      throw Error("the Embree peer keeps its hits only when asked (FrameOptions::keepDeepImage)");
    return *mResult.deep;
  }

  std::string stageLabel(const FrameStage& s) const override {
    switch (s.phase) {
      case StagePhase::Build:
      case StagePhase::Capture:
      case StagePhase::Resolve: return "embree: " + s.name;
      default: return s.name;
    }
  }

 private:
  EmbreeResult mResult;
  // The last BVH, kept only while captures ask to reuse it, and what it was built from.
  std::unique_ptr<EmbreeScene> mBvh;
  const Scene* mBvhScene = nullptr;
  size_t mBvhInstances = 0;
  EmbreeBuildQuality mBvhQuality = EmbreeBuildQuality::Medium;
  int mBvhThreads = 0;
};

}  // namespace

void checkEmbreeOptions(const FrameOptions& o) {
  if (o.approx) throw Error("--technique " + o.approx->name() + " runs on --backend cpu only");
  checkImageSize(o.width, o.height);
  checkEarlyExit(o.resolve);
}

std::unique_ptr<Backend> makeEmbreeBackend() {
  return std::make_unique<EmbreeBackend>();
}

}  // namespace deepimage::backend
