#pragma once
// The Embree peer (issue 7): what a user who wants exact transparency on a CPU would write
// today. One primary ray through each pixel centre collects every hit with an intersection
// filter that records and rejects it, then each tile's hits are shaded with the rasterizer's
// shading (SIMD, in batches of one material), sorted by Fragment::key and composited with the
// same operator. Same scene, view, shading and resolution as the rasterizer, so its image is an
// independent oracle for ours and its cost is the baseline our techniques are measured against.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "deepimage/Technique.h"

namespace deepimage {

// MEDIUM is Embree's default; HIGH adds spatial splits, which report a triangle once per BVH
// leaf that references it, so the peer then removes duplicate hits.
enum class EmbreeBuildQuality { Low, Medium, High };

struct EmbreeOptions {
  int width = 0;
  int height = 0;
  int threads = 0;  // 0: every hardware thread
  Shading shading = Shading::Lit;
  CullMode cull = CullMode::None;  // by the triangle's winding as seen from the camera, like GL
  CompositeOperator op = CompositeOperator::Over;
  float earlyExitVisibility = 0.0f;  // under only; 0 = off (not exact)
  EmbreeBuildQuality buildQuality = EmbreeBuildQuality::Medium;
  bool packets = true;         // rtcIntersect16 over 4x4 pixels; false: rtcIntersect1 per pixel
  bool keepDeepImage = false;  // also return every shaded hit as a DeepImage
  // Shade a tile's hits in batches of one material, several at a time (the rasterizer's SIMD
  // shading, raster::shadeHits). Off, each hit is shaded alone with FragmentShader: the path
  // the SIMD one matches bit for bit, kept for tests.
  bool simdShading = true;
  // Where in its pixel each ray goes: (0.5, 0.5) is the centre, the rasterizer's sample point.
  // Tests move it by a fraction of the rasterizer's sub-pixel snapping to find pixels whose
  // coverage depends on that snapping.
  glm::vec2 sampleOffset{0.5f};
  // A thin lens's sample (the DoF reference, DofReference.h): every ray leaves from this point
  // of the lens, eye-space (x, y) in scene units, and crosses its pixel's pinhole ray on the
  // plane at eye depth lensFocus, which so stays sharp. t is still the eye depth. (0, 0): the
  // pinhole. Perspective views only.
  glm::vec2 lensPoint{0.0f};
  float lensFocus = 1.0f;
  std::function<void(double)> progress;  // fraction of tiles done, from any thread
};

// Stage times of a render. trace, shade, sort and composite run interleaved per tile; each is
// the time worker threads spent in it, summed and divided by the number of workers, so they
// add up to about renderMs, the wall time from the first ray to the last pixel.
struct EmbreeStats {
  // World-space vertices, Embree geometries and the BVH (not the device); reported apart.
  double buildMs = 0.0;
  double traceMs = 0.0;  // rtcIntersect16/1 with the filter callback collecting the hits
  double shadeMs = 0.0;
  double sortMs = 0.0;  // grouping the hits by pixel (and the shared-edge rule), then std::sort
  double compositeMs = 0.0;
  double renderMs = 0.0;
  // The shade stage's CPU time, every worker's summed (CLOCK_THREAD_CPUTIME_ID): unlike the
  // stage times, it leaves out time a thread waited for a core on a loaded machine.
  double shadeCpuMs = 0.0;
  uint64_t triangles = 0;
  uint64_t totalHits = 0;
  // Hits shaded: every hit the filter kept, before duplicates and shared edges are removed.
  uint64_t shadedHits = 0;
  uint32_t maxHitsPerPixel = 0;
  int workers = 0;  // threads that took part in the render
};

struct EmbreeResult {
  Image image;
  EmbreeStats stats;
  std::vector<uint32_t> hitCounts;  // per pixel, row 0 at the top: the depth complexity
  std::optional<DeepImage> deep;    // every shaded hit, when EmbreeOptions::keepDeepImage
};

// A scene's Embree BVH. Static scene (a moving camera, the thesis's benchmark): built once and
// traced for any number of views, the build timed apart from the frames. Dynamic scene: call
// rebuild() before each frame, a BVH built every frame (as renderEmbree does). Not copyable;
// thread-safe to render from one thread at a time.
class EmbreeScene {
 public:
  // Builds the BVH over every instance in world space. Throws Error when Embree fails.
  EmbreeScene(const Scene& scene, EmbreeBuildQuality quality = EmbreeBuildQuality::Medium,
              int threads = 0);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  double buildMs() const;  // of the last build
  uint64_t triangleCount() const;
  // A dynamic scene's next frame: the instances' transforms and the meshes' positions as they
  // are now, into a fresh BVH over the same meshes. Returns (and buildMs() is then) its time.
  // Throws Error when a mesh's vertex count changed or Embree fails.
  double rebuild();
  // The scene must be the one given to the constructor, alive and unchanged. stats.buildMs is
  // this object's build time. Throws Error for a bad size or thread count.
  EmbreeResult render(const View& view, const EmbreeOptions& options) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

// Builds the BVH (options.buildQuality, options.threads) and renders one view.
EmbreeResult renderEmbree(const Scene& scene, const View& view, const EmbreeOptions& options);

const char* toString(EmbreeBuildQuality quality);

}  // namespace deepimage
