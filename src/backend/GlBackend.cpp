// The OpenGL backend behind the seam: include/deepimage/GlRenderer.h's public API, its stage
// times from GL timer queries, its last capture kept on the GPU between resolves.
#include "backend/Backends.h"
#include "deepimage/Error.h"
#include "util/Timing.h"

namespace deepimage::backend {
namespace {

// The GL renderer's own stages that move data between the CPU and the GPU: a real-time frame
// does not pay them every time (the scene stays uploaded, the image is displayed).
constexpr std::string_view kGeometryUpload = "geometry upload";
constexpr std::string_view kReadImage = "read image";

// Adds a GL stage list to the frame; returns the time of its stages other than transfers.
double appendGlStages(std::vector<FrameStage>& out, StagePhase phase,
                      const std::vector<StageTime>& stages) {
  double ms = 0.0;
  for (const StageTime& s : stages) {
    const bool transfer = s.stage == kGeometryUpload || s.stage == kReadImage;
    out.push_back({phase, s.stage, s.ms, transfer});
    if (!transfer) ms += s.ms;
  }
  return ms;
}

class GlBackend final : public Backend {
 public:
  GlBackend() {
    const auto start = util::Clock::now();
    mRenderer = std::make_unique<GlRenderer>();
    mSetup.push_back(
        {StagePhase::Setup, std::string(stage::kCreateGlContext), util::msSince(start)});
  }

  BackendKind kind() const override { return BackendKind::Gl; }
  std::string device() const override { return mRenderer->description(); }
  std::vector<FrameStage> setupStages() const override { return mSetup; }

  std::string describe(const FrameOptions& o) const override {
    return "GL backend (" + device() + "), " + toString(o.layout) + " LFB, " +
           techniqueName(o) + ", " + toString(o.glResolve) + " resolve";
  }

  std::string timingNote(const Frame&) const override {
    return "(GPU stages timed with GL timer queries; read-backs and allocation on the CPU)";
  }

  void capture(const Scene& scene, const View& view, const FrameOptions& o, Frame& frame) override {
    check(o);
    mFrame = mRenderer->capture(scene, view, glOptions(o));
    frame.stages.clear();
    frame.resolve = {};
    frame.lfb = mFrame.lfb;
    frame.counts = mFrame.counts;
    frame.captureMs = appendGlStages(frame.stages, StagePhase::Capture, mFrame.lfb.stages);
  }

  void resolve(glm::vec4 background, const FrameOptions& o, Frame& frame) override {
    // The image is the caller's framebuffer: it lends it to the renderer for the resolve.
    std::swap(mFrame.image, frame.image);
    mRenderer->resolve(background, glOptions(o), mFrame);
    std::swap(mFrame.image, frame.image);
    frame.resolve = mFrame.resolve;
    frame.resolveMs = appendGlStages(frame.stages, StagePhase::Resolve, mFrame.resolve.stages);
  }

  DeepImage readDeepImage(const FrameOptions& o) override {
    return mRenderer->readDeepImage(glOptions(o), mFrame);
  }
  DeepImage readGeometricDeepImage(const FrameOptions& o, std::vector<uint32_t>& normals) override {
    return mRenderer->readDeepImage(glOptions(o), mFrame, normals);
  }

 private:
  static GlRenderOptions glOptions(const FrameOptions& o) {
    return GlRenderOptions{.width = o.width,
                           .height = o.height,
                           .cull = o.cull,
                           .shading = o.shading,
                           .layout = o.layout,
                           .lfb = o.lfb,
                           .resolve = o.resolve,
                           .exactInterpolation = o.glExactInterpolation,
                           .resolveStage = o.glResolve,
                           .readCounts = o.readCounts,
                           .captureGeometry = o.captureGeometry};
  }

  std::unique_ptr<GlRenderer> mRenderer;
  std::vector<FrameStage> mSetup;
  GlFrame mFrame;
};

}  // namespace

void checkGlOptions(const FrameOptions& o) {
  if (o.approx)
    throw Error("--technique " + o.approx->name() + " runs on --backend cpu only");
  checkImageSize(o.width, o.height);
  checkEarlyExit(o.resolve);
  checkGlSupport(o.layout, o.resolve);
  if (o.threads)
    throw Error("--threads sets CPU worker threads and has no meaning with --backend gl");
}

std::unique_ptr<Backend> makeGlBackend() {
  return std::make_unique<GlBackend>();
}

}  // namespace deepimage::backend
