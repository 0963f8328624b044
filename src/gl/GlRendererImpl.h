#pragma once
// GlRenderer's state on the GPU and its steps, one concern a file: GlRenderer.cpp (the public
// calls, context, framebuffer), GlPrograms.cpp (shader permutations), LfbTables.cpp (the
// layout's buffers, bindings, budget, counts read-back), GpuScan.cpp (prefix sums and the
// coalesced block max), GpuCountSummary.cpp, Capture.cpp, Resolve.cpp (the resolve's steps in
// order) with Presort.cpp and one file per resolve path: ResolveFragmentBase.cpp,
// ResolveFragmentBma.cpp, ResolveComputeBase.cpp, ResolveComputeBma.cpp.
#include <epoxy/gl.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "deepimage/Error.h"
#include "deepimage/GlRenderer.h"
#include "gl/EglContext.h"
#include "gl/GlBuffer.h"
#include "gl/GpuScene.h"
#include "gl/ProgramCache.h"
#include "gl/StageTimer.h"
#include "gl/shaders/GlShared.h"
#include "lfb/LayoutMemory.h"
#include "lfb/LfbBase.h"

namespace deepimage {

namespace gl {

inline constexpr uint32_t kNull = LFB_NULL;
inline constexpr uint32_t kScanBlock = 1024;  // prefix_sum.comp's elements per work group

// The start of a stage timed on the CPU that reads results back: after the GPU has finished
// what came before, so the stage does not absorb the GPU time of stages that timer queries
// already measure.
inline lfb::Clock::time_point afterGpu() {
  glFinish();
  return lfb::Clock::now();
}

// Dispatches `groups` work groups of a 1-D compute shader (one that indexes through
// dispatch.glsl), spread over x and y: GL promises only 65535 groups along each axis.
inline void dispatchLinear(uint64_t groups) {
  constexpr uint64_t kMaxAxis = 65535;
  if (groups == 0) return;
  const uint64_t x = std::min(groups, kMaxAxis);
  const uint64_t y = (groups + x - 1) / x;
  if (y > kMaxAxis) throw Error("a compute dispatch of " + std::to_string(groups) + " groups");
  glDispatchCompute(GLuint(x), GLuint(y), 1);
}

// Entries of the count buffer: a count per pixel, or for the coalesced LFB per tiled pixel,
// padded to whole blocks of 32.
inline uint64_t countSlotsOf(LfbLayout layout, int w, int h) {
  return layout == LfbLayout::Coalesced ? lfb::coalescedCountSlots(w, h)
                                        : uint64_t(w) * uint64_t(h);
}

// Layouts that count in a first pass and fill in a second.
inline bool twoPass(LfbLayout l) {
  return l == LfbLayout::Linearized || l == LfbLayout::Coalesced;
}
// Layouts whose lists can be addressed by index (RBS-G sorts them in place).
inline bool addressable(LfbLayout l) {
  return l == LfbLayout::BruteForce || l == LfbLayout::Linearized || l == LfbLayout::Coalesced;
}
// BMA's intervals (not for RBS-G, which sorts whole lists in place).
inline bool usesBma(const Technique& t) {
  return t.allocation == Allocation::Bma && t.sort != SortKind::RegisterBlockGlobal;
}

// One resolve's inputs, shared by its paths.
struct ResolveJob {
  const GlRenderOptions& options;
  glm::vec4 background;
  uint32_t cap;                     // MAX_FRAGS cap, UINT32_MAX for none
  std::vector<uint64_t> intervals;  // covered pixels per BMA interval, capped counts
  GLuint tilesX, tilesY;            // PRESORT's 16x16 tiles
};

}  // namespace gl

struct GlRenderer::Impl {
  gl::EglContext context;
  gl::ProgramCache programs{makeLibrary()};
  gl::GpuScene scene;
  gl::Buffer counts, data, offsets, next, locks, allocator, blockMax;
  gl::Buffer presortOffsets, presortKeys, presortPerm, presortStats;
  gl::Buffer intervalPixels, intervalCursors;  // the compute BMA's pixel lists by interval
  gl::Buffer summary;                          // count_summary.comp's
  gl::Buffer normals;  // a geometry capture's normal per fragment slot (LFB_GEOMETRY)
  // The last capture: its size and layout (the LFB on the GPU is its), and its counts'
  // summary without a cap.
  int capturedWidth = 0, capturedHeight = 0;
  LfbLayout capturedLayout = LfbLayout::Linearized;
  bool capturedGeometry = false;  // normals holds the last capture's
  gl::CountSummary captured{};
  // One per level of the recursive prefix sum: 1024^6 elements is beyond any frame.
  std::array<gl::Buffer, 6> scanSums;
  GLuint fbo = 0, colour = 0, stencil = 0;
  int fboWidth = 0, fboHeight = 0;
  GLuint emptyVao = 0;
  GLuint srgbTables = 0;  // Srgb.h's decode and threshold tables, srgb.glsl's uniform block
  std::unique_ptr<gl::StageTimer> timer;
  uint64_t capacity = 0;  // linked lists: nodes; linked pages: pages; kept across frames
  LfbLayout capacityLayout = LfbLayout::Linearized;

  static gl::ShaderLibrary makeLibrary();
  Impl();
  ~Impl();

  // GlRenderer.cpp
  void ensureFramebuffer(int w, int h);
  void drawFullscreen();
  GlFrame render(const Scene& s, const View& view, const GlRenderOptions& o);

  // GlPrograms.cpp
  static gl::ShaderDefines lfbDefines(LfbLayout layout, const LfbOptions& o);
  GLuint captureProgram(LfbLayout layout, const LfbOptions& o, Shading shading, int pass,
                        bool exact, bool geometry = false);
  // A full-screen fragment shader, or a compute shader over the image (list: over one BMA
  // interval's list of pixels).
  GLuint resolveProgram(LfbLayout layout, const LfbOptions& o, const ResolveOptions& r,
                        uint32_t maxFrags, GlResolveStage stage, bool list);
  GLuint maskProgram(LfbLayout layout, const LfbOptions& o);
  GLuint computeProgram(const std::string& file, gl::ShaderDefines defines = {});

  // LfbTables.cpp
  // Grows the layout's buffers for a frame of `pixels` (capacity: linked nodes or pages);
  // throws Error over the memory budget.
  void ensureTables(LfbLayout layout, const LfbOptions& lo, uint64_t pixels, uint64_t countSlots);
  // Throws Error when a frame of these sizes breaks the memory budget.
  static void checkBudget(const LfbOptions& lo, const lfb::LayoutSizes& sizes,
                          const std::string& what);
  void zeroTables(LfbLayout layout, uint64_t pixels, uint64_t countSlots);
  void bindLfb();
  static void setLfbUniforms(GLuint program, int w, int h, uint64_t cap);
  // The last capture's stored counts per pixel, row-major (brute force: at most its layers).
  std::vector<uint32_t> readCounts(LfbLayout layout, const LfbOptions& lo, int w, int h);

  // GpuScan.cpp
  // Exclusive scan of n uints in buffer `in` into `out` (may be the same), recursively.
  void prefixSum(GLuint in, GLuint out, uint32_t n, size_t level = 0);
  // The coalesced allocation: each block's longest list, scanned into block offsets.
  void blockMaxScan(uint64_t blocks);

  // GpuCountSummary.cpp: the last capture's counts reduced on the GPU with MAX_FRAGS = cap.
  gl::CountSummary summarize(LfbLayout layout, const LfbOptions& lo, int w, int h, uint32_t cap);

  // Capture.cpp
  void capture(const Scene& s, const View& view, const GlRenderOptions& o, GlFrame& frame);
  // One render of the capture's pass, timed as `stage`; the fill pass of a two-pass layout
  // zeroes the counts first, as it counts again.
  void captureRender(const Scene& s, const View& view, const GlRenderOptions& o, int pass,
                     std::vector<StageTime>& stages, const char* stage);

  // Resolve.cpp and one file per path.
  void resolve(glm::vec4 background, const GlRenderOptions& o, GlFrame& frame);
  // The resolve program for this job and MAX_FRAGS, its uniforms set, in use.
  GLuint useResolveProgram(const gl::ResolveJob& job, uint32_t maxFrags, GlResolveStage stage,
                           bool list);
  void presortTemplates(const gl::ResolveJob& job, uint32_t peak, ResolveStats& stats);
  void resolveFragmentBase(const gl::ResolveJob& job, ResolveStats& stats);
  void resolveFragmentBma(const gl::ResolveJob& job, ResolveStats& stats);
  void resolveComputeBase(const gl::ResolveJob& job, ResolveStats& stats);
  void resolveComputeBma(const gl::ResolveJob& job, ResolveStats& stats);
  void clearResolveImage(glm::vec4 background);
};

}  // namespace deepimage
