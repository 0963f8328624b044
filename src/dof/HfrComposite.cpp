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

// Saturation blending of one level's 5x5 cells into dst; false once dst is saturated. The 25
// lists are walked side by side, their i-th discs together, so the unsorted union composites
// nearly in depth order (thesis Fig 8.9). Cells whose discs cannot reach the pixel are left out
// of the walk: they would add nothing, so the order of the others is the same.
bool compositeLevel(const LevelPass& pass, const dof::HfrKernel& kernel, int width, int height,
                    int px, int py, glm::vec4& dst) {
  const HfrLevel& level = *pass.level;
  const dof::LevelCoverage& coverage = *pass.coverage;
  const float side = level.cellSide();
  const glm::vec2 q(float(px) + 0.5f, float(py) + 0.5f);
  const int cx = px >> level.level, cy = py >> level.level;
  const int x0 = std::max(cx - 2, 0), x1 = std::min(cx + 2, level.width - 1);
  const int y0 = std::max(cy - 2, 0), y1 = std::min(cy + 2, level.height - 1);
  std::array<int, 25> cells;  // reaching cells in walk order (y, then x)
  std::array<glm::ivec2, 25> at;
  int active = 0, longest = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const size_t c = level.cell(x, y);
      const glm::vec4 box = coverage.reach[c];
      if (q.x < box.x || q.y < box.y || q.x > box.z || q.y > box.w) continue;
      cells[size_t(active)] = int(c);
      at[size_t(active++)] = {x, y};
      longest = std::max<int>(longest, level.counts[c]);
    }
  if (active == 0) return true;
  const float dl = float(px), dt = float(py), dr = float(width - 1 - px),
              db = float(height - 1 - py);
  const float edge = std::min({dl, dt, dr, db}) + 0.5f;
  for (int i = 0; i < longest; ++i)
    for (int a = 0; a < active; ++a) {
      const size_t c = size_t(cells[size_t(a)]);
      if (i >= level.counts[c]) continue;
      const dof::DiscCoverage& g = coverage.discs[coverage.first[c] + uint32_t(i)];
      const glm::vec2 offset = q - g.pos;
      const float d2 = glm::dot(offset, offset);
      if (d2 >= g.radius2) continue;  // most discs of the 5x5 cells miss the pixel
      if (g.blend <= 0.0f) continue;
      const glm::vec2 origin(float(at[size_t(a)].x) * side, float(at[size_t(a)].y) * side);
      const dof::WorkDisc disc =
          dof::unpack(level.list(at[size_t(a)].x, at[size_t(a)].y)[i], origin, side);
      // The disc's light spread over the discs of its size that reach this pixel.
      const float count =
          edge >= g.radius ? g.interiorCount : kernel.discCount(g.radius, dl, dt, dr, db);
      const float alpha =
          disc.weight * kernel.rampTable(std::sqrt(d2) / g.radius) * g.blend / count;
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
    for (int x = 0; x < w; ++x) {
      glm::vec4 dst(0.0f);
      for (const LevelPass& pass : passes)
        if (!compositeLevel(pass, kernel, w, h, x, y, dst)) break;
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
