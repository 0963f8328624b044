// HFR's compositing pass (thesis section 8.5.4, Algorithm 4): each pixel walks the levels front
// to back (foreground top down to 1, the centre, background 1 up) and, in each, the 5x5 cells
// around it, saturation-blending every disc that covers it until its alpha reaches one.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>

#include "deepimage/DofHfr.h"
#include "deepimage/Error.h"
#include "dof/HfrKernel.h"
#include "dof/HfrPyramid.h"

namespace deepimage {
namespace {

using dof::Disc;
using dof::HfrLevel;

struct LevelPass {
  const HfrLevel* level;
  bool bottom, top;  // no level below to fade in from / above to fade out into
};

// Saturation blending of one level's 5x5 cells into dst; false once dst is saturated. The 25
// lists are walked side by side, their i-th discs together, so the unsorted union composites
// nearly in depth order (thesis Fig 8.9).
bool compositeLevel(const LevelPass& pass, const ThinLens& lens, const dof::HfrKernel& kernel,
                    float blendFactor, int width, int height, int px, int py, glm::vec4& dst) {
  const HfrLevel& level = *pass.level;
  const float side = level.cellSide();
  const float threshold = side;  // CoC_t = 2^level
  const glm::vec2 q(float(px) + 0.5f, float(py) + 0.5f);
  const int cx = px >> level.level, cy = py >> level.level;
  const int x0 = std::max(cx - 2, 0), x1 = std::min(cx + 2, level.width - 1);
  const int y0 = std::max(cy - 2, 0), y1 = std::min(cy + 2, level.height - 1);
  int longest = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) longest = std::max<int>(longest, level.counts[level.cell(x, y)]);
  const float dl = float(px), dt = float(py), dr = float(width - 1 - px),
              db = float(height - 1 - py);
  for (int i = 0; i < longest; ++i)
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        if (i >= level.counts[level.cell(x, y)]) continue;
        const Disc& packed = level.list(x, y)[i];
        const float radius =
            std::max(std::abs(lens.cocRadius(packed.depth)), dof::HfrKernel::kMinRadius);
        const glm::vec2 origin(float(x) * side, float(y) * side);
        const glm::vec2 offset = q - dof::unpackPosition(packed, origin, side);
        const float d2 = glm::dot(offset, offset);
        if (d2 >= radius * radius) continue;  // most discs of the 5x5 cells miss the pixel
        const float blend = dof::levelBlend(radius / threshold, blendFactor, pass.bottom, pass.top);
        if (blend <= 0.0f) continue;
        const dof::WorkDisc disc = dof::unpack(packed, origin, side);
        // The disc's light spread over the discs of its size that reach this pixel.
        const float alpha = disc.weight * kernel.rampTable(std::sqrt(d2) / radius) * blend /
                            kernel.discCount(radius, dl, dt, dr, db);
        const float s = std::min(1.0f - dst.a, alpha * disc.rgba.a);  // eq 8.12
        dst += s * glm::vec4(glm::vec3(disc.rgba), 1.0f);
        if (dst.a >= 1.0f - 1e-6f) return false;  // saturated: nothing behind shows
      }
  return true;
}

Image renderHfrInArena(const DeepImage& image, const ThinLens& lens, const HfrOptions& options,
                       HfrStats* stats);

}  // namespace

Image renderHfr(const DeepImage& image, const ThinLens& lens, const HfrOptions& options,
                HfrStats* stats) {
  if (options.threads < 0) throw Error("HFR: thread count must be positive");
  if (!options.hdr.empty() && options.hdr.size() != image.fragmentCount())
    throw Error("HFR: the HDR stream must have one value a fragment");
  tbb::task_arena arena(options.threads > 0 ? options.threads
                                            : tbb::this_task_arena::max_concurrency());
  return arena.execute([&] { return renderHfrInArena(image, lens, options, stats); });
}

namespace {

Image renderHfrInArena(const DeepImage& image, const ThinLens& lens, const HfrOptions& options,
                       HfrStats* stats) {
  if (!(options.hardness > 0.0f) || !(options.blendFactor >= 0.0f && options.blendFactor < 1.0f))
    throw Error("HFR: hardness must be positive and the blend factor in [0, 1)");
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const dof::HfrPyramids pyramids = dof::buildHfrPyramids(image, lens, options);
  const auto t1 = Clock::now();

  std::vector<LevelPass> passes;
  const auto& fg = pyramids.foreground;
  const auto& bg = pyramids.background;
  for (size_t i = fg.size(); i-- > 0;) passes.push_back({&fg[i], false, i + 1 == fg.size()});
  passes.push_back({&pyramids.centre, true, fg.empty() && bg.empty()});
  for (size_t i = 0; i < bg.size(); ++i) passes.push_back({&bg[i], false, i + 1 == bg.size()});

  // The tables take a few milliseconds: the thesis's hardness is built once a process.
  static const dof::HfrKernel standard(1.5f);
  std::optional<dof::HfrKernel> custom;
  if (options.hardness != 1.5f) custom.emplace(options.hardness);
  const dof::HfrKernel& kernel = custom ? *custom : standard;

  const int w = image.width(), h = image.height();
  Image out(w, h);
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      glm::vec4 dst(0.0f);
      for (const LevelPass& pass : passes)
        if (!compositeLevel(pass, lens, kernel, options.blendFactor, w, h, x, y, dst)) break;
      out.at(x, y) = dst;
    }
  });
  const auto t2 = Clock::now();
  if (stats) {
    stats->levels = int(std::max(fg.size(), bg.size()));
    const auto count = [](const HfrLevel& level) {
      return std::accumulate(level.counts.begin(), level.counts.end(), uint64_t(0));
    };
    stats->discs = count(pyramids.centre);
    for (const auto* pyramid : {&fg, &bg})
      for (const HfrLevel& level : *pyramid) stats->discs += count(level);
    stats->buildMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
    stats->compositeMs = std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  return out;
}

}  // namespace
}  // namespace deepimage
