#pragma once
// deepimage bench --backend gl: one measurement of the GL backend (capture and resolve of a
// view, after warm-up frames), checked against the CPU's reference image.
#include <map>
#include <string>
#include <vector>

#include "deepimage/GlRenderer.h"

namespace deepimage::cli {

struct GlBenchResult {
  std::vector<double> captureMs;  // per timed run: the capture stages (GPU timer queries)
  std::vector<double> resolveMs;  // per timed run: the resolve stages
  std::map<std::string, std::vector<double>> stages;  // capture and resolve stages by name
  std::vector<std::string> stageOrder;
  std::vector<MemoryPart> memory;
  uint64_t fragments = 0;
  uint32_t peak = 0;
  // Over every frame, the least share of pixels within 1/255 of the CPU reference in every
  // channel, and bit-identical to it.
  double withinFraction = 0.0;
  double identicalFraction = 0.0;
};

// Pixels of `image` within 1/255 of `expected` in every channel, and bit-identical, as
// fractions.
std::pair<double, double> agreement(const Image& expected, const Image& image);

// Times `repeat` frames after `warmup` of the view on the GL backend, as a real-time renderer
// runs them: the per-pixel counts stay on the GPU (GlRenderOptions::readCounts off). Excluded
// from the times: the one-off geometry upload and shader compiles, and reading the image back
// (a renderer displays it); included: the few words read back that the CPU needs to pick
// programs and size buffers (the count summary for BMA's intervals and BASE's MAX_FRAGS,
// PRESORT's template total).
GlBenchResult benchGl(GlRenderer& renderer, const Scene& scene, const View& view,
                      const GlRenderOptions& options, int warmup, int repeat,
                      const Image& expected);

}  // namespace deepimage::cli
