// Layers (Schedl and Wimmer 2012 as thesis section 8.6 ran it): the depth-peeled fragments are
// split by CoC into intervals spanning the scene's CoC range; each interval's fragments make a
// layer, blurred by a disc of the interval's CoC radius, and the blurred layers are composited
// front to back. A min/max depth mipmap bounds the CoC range (its top) and tells which tiles
// hold an interval's fragments (a fine level), so a layer is built and blurred only where it
// can show.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <vector>

#include "deepimage/DofLayers.h"
#include "deepimage/Error.h"
#include "deepimage/Fragment.h"
#include "dof/NBuffers.h"
#include "dof/PeeledLayers.h"

namespace deepimage {
namespace {

using dof::PeeledLayers;
using dof::WRange;

constexpr int kPeeled = 4;     // depth-peeling passes (thesis: 4)
constexpr int kTileLevel = 4;  // the mipmap level whose 16x16 tiles decide where a layer is

// The min/max mipmap of w = 1/depth over all peeled layers: level 0 per pixel, each level above
// the 2x2 reduction of the one below; the last level is 1x1.
std::vector<std::vector<WRange>> minMaxMipmap(const PeeledLayers& layers,
                                              std::vector<glm::ivec2>& sizes) {
  std::vector<std::vector<WRange>> levels(1);
  sizes = {{layers.width, layers.height}};
  levels[0].resize(size_t(layers.width) * size_t(layers.height));
  tbb::parallel_for(0, layers.height, [&](int y) {
    for (int x = 0; x < layers.width; ++x) {
      WRange& r = levels[0][size_t(y) * size_t(layers.width) + size_t(x)];
      for (int l = 0; l < layers.count; ++l)
        if (const float w = layers.at(l, x, y).w; w > 0.0f)
          r.least = std::min(r.least, w), r.greatest = std::max(r.greatest, w);
    }
  });
  while (sizes.back().x > 1 || sizes.back().y > 1) {
    const glm::ivec2 below = sizes.back(), size = (below + 1) / 2;
    std::vector<WRange> next(size_t(size.x) * size_t(size.y));
    const std::vector<WRange>& in = levels.back();
    for (int y = 0; y < size.y; ++y)
      for (int x = 0; x < size.x; ++x) {
        WRange& r = next[size_t(y) * size_t(size.x) + size_t(x)];
        for (int cy = 2 * y; cy < std::min(2 * y + 2, below.y); ++cy)
          for (int cx = 2 * x; cx < std::min(2 * x + 2, below.x); ++cx) {
            const WRange& c = in[size_t(cy) * size_t(below.x) + size_t(cx)];
            r.least = std::min(r.least, c.least), r.greatest = std::max(r.greatest, c.greatest);
          }
      }
    levels.push_back(std::move(next));
    sizes.push_back(size);
  }
  return levels;
}

// A box of pixels, inclusive; empty when x0 > x1.
struct Box {
  int x0 = 1, y0 = 1, x1 = 0, y1 = 0;
  bool empty() const { return x0 > x1 || y0 > y1; }
  int width() const { return x1 - x0 + 1; }
};

Image renderLayersInArena(const DeepImage& sorted, const ThinLens& lens,
                          const LayersOptions& options, LayersStats* stats) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const PeeledLayers peeled = dof::peelLayers(sorted, kPeeled, options.hdr);
  std::vector<glm::ivec2> sizes;
  const auto mipmap = minMaxMipmap(peeled, sizes);
  const auto t1 = Clock::now();

  const int w = peeled.width, h = peeled.height;
  Image out(w, h);
  LayersStats local;
  const WRange whole = mipmap.back()[0];
  if (whole.least <= whole.greatest) {
    // r(w) = (s/2)(1 - F w), s/2 being the CoC diameter at 2F (eq 8.6): decreasing in w.
    const float F = lens.focusDistance(), halfS = lens.cocDiameter(2.0f * F);
    const auto radius = [&](float wv) { return halfS * (1.0f - F * wv); };
    const float rNear = radius(whole.greatest), rFar = radius(whole.least);
    const int n = rFar > rNear ? options.layers : 1;
    const float span = rFar > rNear ? (rFar - rNear) / float(n) : 0.0f;
    const auto intervalOf = [&](float r) {
      return span > 0.0f ? std::clamp(int((r - rNear) / span), 0, n - 1) : 0;
    };
    const int tileLevel = std::min(kTileLevel, int(sizes.size()) - 1);
    const glm::ivec2 tiles = sizes[size_t(tileLevel)];
    const std::vector<WRange>& tileRanges = mipmap[size_t(tileLevel)];
    // A layer, prefix-summed along rows in double: a difference of two long sums keeps every digit.
    std::vector<glm::dvec4> source(size_t(w) * size_t(h));
    for (int i = 0; i < n; ++i) {  // near to far: r grows with depth
      const float a = rNear + float(i) * span, b = rNear + float(i + 1) * span;
      // The interval's blur: none for the one holding the focus plane, else its middle CoC.
      const float blur = a <= 0.0f && b >= 0.0f ? 0.0f : std::abs(0.5f * (a + b));
      // The tiles whose CoC range meets the interval bound where the layer has fragments.
      Box content;
      content.x0 = w, content.y0 = h, content.x1 = -1, content.y1 = -1;
      for (int ty = 0; ty < tiles.y; ++ty)
        for (int tx = 0; tx < tiles.x; ++tx) {
          const WRange& t = tileRanges[size_t(ty) * size_t(tiles.x) + size_t(tx)];
          if (t.least > t.greatest) continue;
          const int first = intervalOf(radius(t.greatest)), last = intervalOf(radius(t.least));
          if (i < first || i > last) continue;
          content.x0 = std::min(content.x0, tx << tileLevel);
          content.y0 = std::min(content.y0, ty << tileLevel);
          content.x1 = std::max(content.x1, std::min(((tx + 1) << tileLevel) - 1, w - 1));
          content.y1 = std::max(content.y1, std::min(((ty + 1) << tileLevel) - 1, h - 1));
        }
      if (content.empty()) continue;
      // The layer: each pixel's fragments in this interval composited in depth order, then
      // summed along the row (over the content box; zero outside it).
      std::atomic<bool> held{false};
      tbb::parallel_for(content.y0, content.y1 + 1, [&](int y) {
        glm::dvec4 running(0.0);
        for (int x = content.x0; x <= content.x1; ++x) {
          glm::vec4 c(0.0f);
          for (int l = 0; l < peeled.count; ++l) {
            const dof::PeeledTexel& t = peeled.at(l, x, y);
            if (t.w == 0.0f) break;
            if (intervalOf(radius(t.w)) != i) continue;
            held.store(true, std::memory_order_relaxed);
            const glm::vec4 f = dof::texelColour(t.rgba, t.hdr);
            c += (1.0f - c.a) * f.a * glm::vec4(glm::vec3(f), 1.0f);
          }
          running += glm::dvec4(c);
          source[size_t(y) * size_t(w) + size_t(x)] = running;
        }
      });
      if (!held) continue;  // the tiles' CoC ranges spanned it, but no fragment is in it
      ++local.layers;
      local.largestRadius = std::max(local.largestRadius, blur);
      // The disc blur, normalised by the disc's pixels inside the image (so a wall keeps its
      // colour to the image's edges), composited under what is in front.
      const int reach = int(std::floor(blur));
      const Box target{std::max(content.x0 - reach, 0), std::max(content.y0 - reach, 0),
                       std::min(content.x1 + reach, w - 1), std::min(content.y1 + reach, h - 1)};
      std::vector<int> halfWidth(size_t(reach) + 1);
      for (int dy = 0; dy <= reach; ++dy)
        halfWidth[size_t(dy)] = int(std::floor(std::sqrt(blur * blur - float(dy * dy))));
      tbb::parallel_for(target.y0, target.y1 + 1, [&](int y) {
        for (int x = target.x0; x <= target.x1; ++x) {
          glm::vec4& dst = out.at(x, y);
          if (dst.a >= 1.0f) continue;
          glm::dvec4 sum(0.0);
          int taps = 0;
          for (int dy = -reach; dy <= reach; ++dy) {
            const int sy = y + dy;
            if (sy < 0 || sy >= h) continue;
            const int hw = halfWidth[size_t(std::abs(dy))];
            const int lo = std::max(x - hw, 0), hi = std::min(x + hw, w - 1);
            taps += hi - lo + 1;
            if (sy < content.y0 || sy > content.y1) continue;
            const int clo = std::max(lo, content.x0), chi = std::min(hi, content.x1);
            if (clo > chi) continue;
            const glm::dvec4* row = source.data() + size_t(sy) * size_t(w);
            sum += row[chi] - (clo > content.x0 ? row[clo - 1] : glm::dvec4(0.0));
          }
          dst += (1.0f - dst.a) * glm::vec4(sum / double(taps));
        }
      });
    }
  }
  const auto t2 = Clock::now();
  if (stats) {
    *stats = local;
    stats->buildMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
    stats->blurMs = std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  return out;
}

}  // namespace

Image renderLayers(const DeepImage& sorted, const ThinLens& lens, const LayersOptions& options,
                   LayersStats* stats) {
  if (options.layers < 1 || options.layers > 1024)
    throw Error("Layers: layers must be between 1 and 1024");
  if (options.threads < 0) throw Error("Layers: thread count must be positive");
  tbb::task_arena arena(options.threads > 0 ? options.threads
                                            : tbb::this_task_arena::max_concurrency());
  return arena.execute([&] { return renderLayersInArena(sorted, lens, options, stats); });
}

}  // namespace deepimage
