#include "BenchGl.h"

#include <algorithm>
#include <cmath>

namespace deepimage::cli {
namespace {

bool excluded(const std::string& stage) {
  return stage == "geometry upload" || stage == "read image";
}

}  // namespace

std::pair<double, double> agreement(const Image& expected, const Image& image) {
  if (expected.pixels.size() != image.pixels.size() || expected.pixels.empty()) return {0.0, 0.0};
  size_t within = 0, identical = 0;
  for (size_t p = 0; p < image.pixels.size(); ++p) {
    float e = 0.0f;
    for (int c = 0; c < 4; ++c)
      e = std::max(e, std::abs(expected.pixels[p][c] - image.pixels[p][c]));
    within += e <= 1.0f / 255.0f + 1e-5f;
    identical += expected.pixels[p] == image.pixels[p];
  }
  const double n = double(image.pixels.size());
  return {double(within) / n, double(identical) / n};
}

GlBenchResult benchGl(GlRenderer& renderer, const Scene& scene, const View& view,
                      const GlRenderOptions& options, int warmup, int repeat,
                      const Image& expected) {
  GlBenchResult r;
  // A real-time frame: the counts stay on the GPU, summarised there.
  GlRenderOptions o = options;
  o.readCounts = false;
  for (int i = 0; i < warmup + repeat; ++i) {
    GlFrame frame = renderer.capture(scene, view, o);
    renderer.resolve(scene.background, o, frame);
    // Every frame against the CPU's image: the worst of them is the row's.
    const auto [within, identical] = agreement(expected, frame.image);
    r.withinFraction = i == 0 ? within : std::min(r.withinFraction, within);
    r.identicalFraction = i == 0 ? identical : std::min(r.identicalFraction, identical);
    if (i == 0) {
      r.memory = frame.lfb.memory;
      r.fragments = frame.lfb.fragments;
      r.peak = frame.resolve.peak;
    }
    if (i < warmup) continue;
    double capture = 0.0, resolve = 0.0;
    auto record = [&r](const std::string& name, double ms) {
      if (!r.stages.count(name)) r.stageOrder.push_back(name);
      r.stages[name].push_back(ms);
    };
    for (const StageTime& s : frame.lfb.stages) {
      if (excluded(s.stage)) continue;
      capture += s.ms;
      record(s.stage, s.ms);
    }
    for (const StageTime& s : frame.resolve.stages) {
      if (excluded(s.stage)) continue;
      resolve += s.ms;
      record("resolve: " + s.stage, s.ms);
    }
    r.captureMs.push_back(capture);
    r.resolveMs.push_back(resolve);
  }
  return r;
}

}  // namespace deepimage::cli
