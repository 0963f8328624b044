#pragma once
// The backend seam: one interface that the CPU rasterizer, the OpenGL backend and the Embree
// peer sit behind, and the registry the CLI looks their names up in. A frame is a capture (the
// LFB, or every hit of the rays) and any number of resolves of it; each reports its stages by
// phase, so a caller adds times up by what they are, never by parsing their names.
// A new backend is a class behind this interface, a file in src/backend, and one registry line
// (src/backend/BackendRegistry.cpp).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "deepimage/ApproxOit.h"
#include "deepimage/DeepImage.h"
#include "deepimage/EmbreeRenderer.h"
#include "deepimage/GlRenderer.h"
#include "deepimage/Image.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "deepimage/Technique.h"

namespace deepimage {

enum class BackendKind : uint8_t { Cpu, Gl, Embree, Count };

// What a stage's time is part of. Setup: once per backend (a GL context). Build: an
// acceleration structure the frame needs (Embree's BVH). Capture and Resolve: the frame's two
// halves. Output: writing files. Total: the whole command.
enum class StagePhase : uint8_t { Setup, Build, Capture, Resolve, Output, Total };

struct FrameStage {
  StagePhase phase = StagePhase::Capture;
  std::string name;  // as the backend names it: "geometry", "sort + composite", "trace"
  double ms = 0.0;
  // Moves data between the CPU and a device (GL's geometry upload and image read-back): a
  // real-time frame does not pay it every time, so frame times leave it out.
  bool transfer = false;
};

// The stage names the CLI and the backends add themselves; the layouts and resolves name
// their own stages (LfbStats::stages, ResolveStats::stages).
namespace stage {
inline constexpr std::string_view kLoadScene = "load scene";
inline constexpr std::string_view kCreateGlContext = "create GL context";
inline constexpr std::string_view kBuildBvh = "build BVH";
inline constexpr std::string_view kTrace = "trace";
inline constexpr std::string_view kShade = "shade";
inline constexpr std::string_view kSort = "sort";
inline constexpr std::string_view kComposite = "composite";
inline constexpr std::string_view kApproximateResolve = "approximate resolve";
inline constexpr std::string_view kWriteDeepImage = "write deep image";
inline constexpr std::string_view kWriteDeepImageFromGpu =
    "write deep image (read back from the GPU)";
inline constexpr std::string_view kWriteImage = "write";
inline constexpr std::string_view kTotal = "total";
inline constexpr std::string_view kTotalWall = "total (wall)";
}  // namespace stage

// The largest image side any backend renders (the rasterizer's guard band and tile indices).
inline constexpr int kMaxImageSide = 16384;
// Throws Error "image size WxH is out of range (1 to 16384 per side)" unless both sides fit.
void checkImageSize(int width, int height);
// Throws Error unless the early-exit visibility is a number in [0, 1) and, when on, the
// operator is under (front to back): the one wording of that rule.
void checkEarlyExit(const ResolveOptions& resolve);
// The resolve a frame runs, as reports name it: the approximation's, else the technique's.
// Worker threads a request for `requested` gets (0: every hardware thread).
int workerThreadCount(int requested);

// One frame's request, for any backend; each backend reads what applies to it and check()
// refuses what it cannot honour.
struct FrameOptions {
  int width = 0;
  int height = 0;
  int threads = 0;  // CPU and Embree workers, 0: every hardware thread; GL: must be 0
  Shading shading = Shading::Lit;
  CullMode cull = CullMode::None;
  LfbLayout layout = LfbLayout::Linearized;  // the LFB backends (CPU, GL)
  LfbOptions lfb;
  ResolveOptions resolve;  // technique, operator, early exit, MAX_FRAGS (Embree: op, early exit)
  // Per-pixel counts read into Frame::counts (on GL a read-back a real-time frame skips).
  bool readCounts = true;
  // Keep what readDeepImage needs: the LFB backends always can; Embree keeps its hits only when
  // asked (a copy of every hit).
  bool keepDeepImage = false;
  // Time the shading per fragment (RasterOptions::timeShading; the Embree peer always does).
  bool timeShading = false;
  // Keep each fragment's normal beside it (readGeometricDeepImage), where the backend can.
  bool captureGeometry = false;
  // An approximate resolve (ApproxOit.h) instead of resolve.technique: the CPU backend's, on
  // the linearized LFB, whose lists keep the order fragments arrived in.
  std::optional<ApproxTechnique> approx;
  bool glExactInterpolation = true;
  GlResolveStage glResolve = GlResolveStage::Fragment;
  EmbreeBuildQuality bvhQuality = EmbreeBuildQuality::Medium;
  // Embree, a static scene: the first capture of a scene builds the BVH (a Build stage of that
  // frame only) and later captures of the same Scene object, unchanged, trace it again. Off: a
  // BVH built every frame (a dynamic scene).
  bool reuseBvh = false;
  std::function<void(double)> progress;  // fraction of the capture done, from any thread
};

// The resolve a frame runs, as reports name it: the approximation's, else the technique's.
inline std::string techniqueName(const FrameOptions& options) {
  return options.approx ? options.approx->name() : options.resolve.technique.name();
}

// What a capture and its resolves report. The LFB backends fill lfb and resolve; Embree fills
// embree (and lfb.raster stays empty).
struct Frame {
  Image image;
  std::vector<FrameStage> stages;  // the capture's, then each resolve's, in order
  // The frame's time as this backend measures it: CPU wall time of the capture; the GPU's
  // timer queries of the capture stages (transfers apart); Embree's BVH build and trace and
  // shade. resolveMs likewise for the last resolve (Embree: sort and composite).
  double captureMs = 0.0;
  double resolveMs = 0.0;
  std::vector<uint32_t> counts;  // per pixel, row 0 at the top (when FrameOptions::readCounts)
  LfbStats lfb;
  ResolveStats resolve;
  std::optional<EmbreeStats> embree;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual BackendKind kind() const = 0;
  // The device for reports ("" on the CPU backends; the GL context's description).
  virtual std::string device() const { return ""; }
  // Stages creating the backend took (the GL context), to report once.
  virtual std::vector<FrameStage> setupStages() const { return {}; }
  // Throws Error naming the first option this backend cannot run (its registry line's check).
  void check(const FrameOptions& options) const;
  // Captures the view; starts frame afresh (stages, counts, stats).
  virtual void capture(const Scene& scene, const View& view, const FrameOptions& options,
                       Frame& frame) = 0;
  // Resolves the last capture into frame.image with options.resolve (any number of times, any
  // technique; RBS-G sorts the LFB in place) and appends its stages.
  virtual void resolve(glm::vec4 background, const FrameOptions& options, Frame& frame) = 0;
  // Every fragment of the last capture (before an RBS-G resolve sorts them in place).
  virtual DeepImage readDeepImage(const FrameOptions& options) = 0;
  // The same with each fragment's eye-space normal (octahedral) in `normals`, parallel to the
  // fragments, when the capture kept them (FrameOptions::captureGeometry on a backend that
  // captures geometry: the CPU's and GL's); otherwise `normals` is left empty.
  virtual DeepImage readGeometricDeepImage(const FrameOptions& options,
                                           std::vector<uint32_t>& normals) {
    normals.clear();
    return readDeepImage(options);
  }
  // What runs, for the line a report starts with after the scene, view and size:
  // "4 threads, linearized LFB, BMA-RBS-L", "GL backend (llvmpipe ...), ...".
  virtual std::string describe(const FrameOptions& options) const = 0;
  // How the stages were timed, a line printed under them ("" when nothing needs saying).
  virtual std::string timingNote(const Frame&) const { return ""; }
  // A stage as the reports print it: "capture: geometry", "resolve: sort + composite",
  // "embree: trace", "load scene".
  virtual std::string stageLabel(const FrameStage& stage) const;
};

// One registry line per backend, in BackendKind order (a static_assert holds the table to the
// enum). A backend not built into this library (Embree without Embree) is listed, unavailable.
struct BackendInfo {
  BackendKind kind;
  const char* name;     // as --backend takes it
  const char* summary;  // one line for --help
  bool usesLfb;         // takes --lfb, --technique, MAX_FRAGS and the LFB's memory options
  bool available;
  // Throws Error naming the first option the backend cannot run: callable before any work,
  // without a backend (no GL context).
  void (*check)(const FrameOptions& options);
  std::unique_ptr<Backend> (*create)();  // nullptr when not available
};

std::span<const BackendInfo> backends();
const BackendInfo& backendInfo(BackendKind kind);
// By --backend name; throws Error listing the names.
const BackendInfo& findBackend(std::string_view name);
// Throws Error when the backend is not built in, or (BackendInfo::check) cannot run options.
void checkBackendOptions(BackendKind kind, const FrameOptions& options);
// Throws Error when the backend is not built in, or cannot start (no GL context).
std::unique_ptr<Backend> makeBackend(BackendKind kind);

}  // namespace deepimage
