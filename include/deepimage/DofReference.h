#pragma once
// The depth-of-field reference (thesis ch. 8's ground truth, issue 20): distributed ray tracing
// through the thin lens with the Embree peer. Each of N lens samples is a full peer frame from
// that point of the aperture (every hit of every ray shaded and composited exactly as the peer
// does, so transparency works); the frames are averaged in linear light. Needs Embree
// (deepimage::embree); docs/DOF.md.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "deepimage/EmbreeRenderer.h"
#include "deepimage/Image.h"
#include "deepimage/Scene.h"
#include "deepimage/ThinLens.h"

namespace deepimage {

struct DofReferenceOptions {
  int width = 0;
  int height = 0;
  int samples = 64;  // N lens samples a pixel (>= 1)
  int threads = 0;   // 0: every hardware thread
  Shading shading = Shading::Lit;
  std::function<void(double)> progress;  // fraction of the N frames done
};

// How the mean changed when its sample count doubled: the image at n/2 samples against the
// image at n (the first n/2 samples are the n/2 image's own, the sequence being progressive).
struct DofConvergenceStep {
  int samples = 0;    // n
  double rmse = 0.0;  // util::compareImages's, premultiplied colour over [0, 1]
  double psnr = 0.0;  // dB, +infinity when equal
};

struct DofReferenceStats {
  int samples = 0;
  double buildMs = 0.0;   // the BVHs, once
  double renderMs = 0.0;  // all N frames and the averaging
  uint64_t hits = 0;      // over all frames (an emitting scene's emission frames too)
  // n = 2, 4, 8, ... up to N, and N itself (against floor(N / 2)) when N is no power of two.
  std::vector<DofConvergenceStep> convergence;
};

// Lens sample i of any N, on the unit disc: Halton points (bases 2, 3; index i + 1) through
// Shirley and Chiu's concentric map, so every prefix is spread evenly (low discrepancy).
glm::vec2 lensSample(int i);

// What the reference traces: the scene's BVH and, when the scene emits (Material::emission,
// DofHdr.h), its emission scene's, whose frames times emissionScale() add the light above the
// 8-bit colour. Built once, traced for any view; the scene must outlive it, unchanged.
class DofReferenceScene {
 public:
  explicit DofReferenceScene(const Scene& scene, int threads = 0);
  ~DofReferenceScene();
  DofReferenceScene(const DofReferenceScene&) = delete;
  DofReferenceScene& operator=(const DofReferenceScene&) = delete;

  const EmbreeScene& colour() const { return *mColour; }
  const EmbreeScene* emission() const { return mEmission.get(); }  // null: nothing emits
  float emissionScale() const { return mEmissionScale; }
  double buildMs() const;

 private:
  float mEmissionScale;  // set by mEmissionScene's initializer: declared before it
  Scene mEmissionScene;
  std::unique_ptr<EmbreeScene> mColour, mEmission;
};

// The view's image through the lens, linear premultiplied RGBA over the scene's background
// (HDR where the scene emits), at the pixel centres (no anti-aliasing, like the deep image the
// other methods read). Throws Error for a bad size or sample count or an orthographic view.
Image renderDofReference(const DofReferenceScene& scene, const View& view, const ThinLens& lens,
                         const DofReferenceOptions& options, DofReferenceStats* stats = nullptr);
// Builds the BVHs, then the above.
Image renderDofReference(const Scene& scene, const View& view, const ThinLens& lens,
                         const DofReferenceOptions& options, DofReferenceStats* stats = nullptr);

}  // namespace deepimage
