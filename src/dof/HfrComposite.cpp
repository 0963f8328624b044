// HFR's compositing pass (thesis section 8.5.4, Algorithm 4): each pixel walks the levels front
// to back (foreground top down to 1, the centre, background 1 up) and, in each, the 5x5 cells
// around it, saturation-blending every disc that covers it until its alpha reaches one.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <optional>

#include "deepimage/DofHfr.h"
#include "deepimage/Error.h"
#include "dof/HfrCoverage.h"
#include "dof/HfrKernel.h"
#include "dof/HfrPyramid.h"

namespace deepimage {
namespace {

using dof::Disc;
using dof::HfrLevel;

struct LevelPass {
  const HfrLevel* level;
  const dof::LevelCoverage* coverage;
};

// The discs of a level that may cover some pixel of a run along a row: the pixels of one row
// inside one cell share its 5x5 cells, so the walk is worked out once for the run.
struct RunCache {
  int cell = -1;  // the cell column the list is for (the row is fixed)
  std::vector<const dof::DiscCoverage*> list;
};

// The walk of Algorithm 4 over the 5x5 cells around cell (cx, cy): their 25 lists side by side,
// i-th discs together, so the unsorted union composites nearly in depth order (thesis Fig 8.9).
// Discs that cannot reach a pixel centre of the run (row y, centres xFirst..xLast) are left out:
// they would add nothing, so the order of the others is the walk's.
void buildRun(const HfrLevel& level, const dof::LevelCoverage& coverage, int cx, int cy, float y,
              float xFirst, float xLast, std::vector<const dof::DiscCoverage*>& out) {
  out.clear();
  const int x0 = std::max(cx - 2, 0), x1 = std::min(cx + 2, level.width - 1);
  const int y0 = std::max(cy - 2, 0), y1 = std::min(cy + 2, level.height - 1);
  std::array<glm::ivec2, 25> cells;
  int active = 0, longest = 0;
  for (int j = y0; j <= y1; ++j)
    for (int i = x0; i <= x1; ++i) {
      const glm::vec4 box = coverage.reach[level.cell(i, j)];
      if (xLast < box.x || y < box.y || xFirst > box.z || y > box.w) continue;
      cells[size_t(active++)] = {i, j};
      longest = std::max<int>(longest, level.counts[level.cell(i, j)]);
    }
  for (int n = 0; n < longest; ++n)
    for (int a = 0; a < active; ++a) {
      const glm::ivec2 at = cells[size_t(a)];
      const size_t c = level.cell(at.x, at.y);
      if (n >= level.counts[c]) continue;
      const dof::DiscCoverage& g = coverage.discs[coverage.first[c] + uint32_t(n)];
      if (g.blend <= 0.0f) continue;
      const float r = dof::widenedRadius(g.radius);
      if (std::abs(g.pos.y - y) > r || g.pos.x + r < xFirst || g.pos.x - r > xLast) continue;
      out.push_back(&g);
    }
}

// Saturation blending of one level into dst; false once dst is saturated.
bool compositeLevel(const LevelPass& pass, const dof::HfrKernel& kernel, int width, int height,
                    int px, int py, RunCache& run, glm::vec4& dst) {
  const HfrLevel& level = *pass.level;
  const int cx = px >> level.level;
  if (run.cell != cx) {
    const float first = float(cx << level.level) + 0.5f;
    const float last = float(std::min((cx + 1) << level.level, width) - 1) + 0.5f;
    buildRun(level, *pass.coverage, cx, py >> level.level, float(py) + 0.5f, first, last, run.list);
    run.cell = cx;
  }
  if (run.list.empty()) return true;
  const glm::vec2 q(float(px) + 0.5f, float(py) + 0.5f);
  const float dl = float(px), dt = float(py), dr = float(width - 1 - px),
              db = float(height - 1 - py);
  const float edge = std::min({dl, dt, dr, db}) + 0.5f;
  for (const dof::DiscCoverage* candidate : run.list) {
    const dof::DiscCoverage& g = *candidate;
    const glm::vec2 offset = q - g.pos;
    const float d2 = glm::dot(offset, offset);
    if (d2 >= g.radius2) continue;  // most discs of the 5x5 cells miss the pixel
    // The disc's light spread over the discs of its size that reach this pixel.
    const float count =
        edge >= g.radius ? g.interiorCount : kernel.discCount(g.radius, dl, dt, dr, db);
    const float alpha = g.weight * kernel.rampTable(std::sqrt(d2) / g.radius) * g.blend / count;
    const float s = std::min(1.0f - dst.a, alpha * g.rgba.a);  // eq 8.12
    dst += s * glm::vec4(glm::vec3(g.rgba), 1.0f);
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

  // The tables take a few milliseconds: the thesis's hardness is built once a process.
  static const dof::HfrKernel standard(1.5f);
  std::optional<dof::HfrKernel> custom;
  if (options.hardness != 1.5f) custom.emplace(options.hardness);
  const dof::HfrKernel& kernel = custom ? *custom : standard;

  // Front to back: foreground top down to 1, the centre, background 1 up. Level 0 has no level
  // below to fade in from, a pyramid's top none above to fade out into.
  struct Level {
    const HfrLevel* level;
    bool bottom, top;
  };
  std::vector<Level> order;
  const auto& fg = pyramids.foreground;
  const auto& bg = pyramids.background;
  for (size_t i = fg.size(); i-- > 0;) order.push_back({&fg[i], false, i + 1 == fg.size()});
  order.push_back({&pyramids.centre, true, fg.empty() && bg.empty()});
  for (size_t i = 0; i < bg.size(); ++i) order.push_back({&bg[i], false, i + 1 == bg.size()});
  std::vector<dof::LevelCoverage> coverage;
  coverage.reserve(order.size());
  for (const Level& l : order)
    coverage.push_back(
        dof::levelCoverage(*l.level, lens, kernel, options.blendFactor, l.bottom, l.top));
  std::vector<LevelPass> passes;
  for (size_t i = 0; i < order.size(); ++i) passes.push_back({order[i].level, &coverage[i]});

  const int w = image.width(), h = image.height();
  Image out(w, h);
  tbb::parallel_for(0, h, [&](int y) {
    std::vector<RunCache> runs(passes.size());  // a row's current run at each level
    for (int x = 0; x < w; ++x) {
      glm::vec4 dst(0.0f);
      for (size_t l = 0; l < passes.size(); ++l)
        if (!compositeLevel(passes[l], kernel, w, h, x, y, runs[l], dst)) break;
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
