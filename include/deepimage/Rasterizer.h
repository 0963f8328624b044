#pragma once
// The CPU rasterizer. It follows OpenGL's rasterization rules: pixel centres at +0.5, a
// top-left fill rule on fixed-point coordinates with 14 sub-pixel bits (shared edges cover each
// pixel exactly once), homogeneous clipping against the near and far planes, perspective-correct
// attributes, no culling unless asked. Work is binned into screen tiles that worker threads
// take whole, so every pixel receives its fragments in primitive order whatever the thread
// count: the output is deterministic.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "deepimage/CaptureSink.h"
#include "deepimage/Scene.h"

namespace deepimage {

enum class CullMode { None, Back, Front };
// What a fragment's colour shows: the lit material (default), the material alone, a
// debugging view of the interpolated texture coordinates or normals, or the material's colour
// and alpha with no texture or light (constant: visibility only, shading out of the picture).
enum class Shading { Lit, Unlit, Uv, Normal, Constant };

// What the rasterizer writes every frame besides the fragments (set-up triangles, tile bins, the
// coverage its first pass keeps for the others), kept from one frame to the next the way a
// real-time renderer keeps its buffers. Frames that share one reuse that memory instead of
// faulting fresh pages in: without it the power plant's second and third frames took 1.3x
// and 1.1x as long as later ones. Holds the largest frame's memory until released. One
// render at a time per workspace.
class RasterWorkspace;
std::shared_ptr<RasterWorkspace> makeRasterWorkspace();

struct RasterOptions {
  int width = 0;
  int height = 0;
  int threads = 0;  // 0: every hardware thread
  CullMode cull = CullMode::None;
  Shading shading = Shading::Lit;
  // Shade row spans several fragments at a time (SIMD). Off, every fragment is shaded alone:
  // the path the SIMD one must match bit for bit, kept for tests.
  bool simdShading = true;
  // Also time the SIMD shading of fragments (RasterStats::shadeThreadMs): a cycle-counter read
  // either side of each call, so off unless asked, for a per-fragment figure beside the peers'.
  bool timeShading = false;
  // Called with a fraction in [0, 1] as tiles complete; may be called from any thread.
  std::function<void(double)> progress;
  // Null: buffers for this render only.
  std::shared_ptr<RasterWorkspace> workspace;
};

struct StageTime {
  std::string stage;
  double ms = 0.0;
};

struct RasterStats {
  uint64_t trianglesSubmitted = 0;
  uint64_t trianglesRejected = 0;  // outside the frustum, degenerate or culled
  uint64_t trianglesClipped = 0;   // crossed a clip plane and were cut
  uint64_t trianglesRasterized = 0;
  std::vector<uint64_t> fragmentsPerPass;
  std::vector<StageTime> stages;  // geometry, then one entry per pass
  // With RasterOptions::timeShading: thread time spent in SIMD shading (interpolation, texture
  // LOD and shading; not the capture) summed over threads, and the fragments it shaded.
  double shadeThreadMs = 0.0;
  uint64_t shadedFragments = 0;
};

// Renders the view of the scene into the sink, running every pass the sink asks for over one
// geometry set-up. Throws Error for a bad size.
RasterStats rasterize(const Scene& scene, const View& view, const RasterOptions& options,
                      CaptureSink& sink);

const char* toString(Shading shading);
const char* toString(CullMode cull);

}  // namespace deepimage
