// Rays (Lee, Eisemann and Seidel 2010 as thesis section 8.6 ran it): every pixel sends jittered
// rays through the thin lens into the depth-peeled layers and marches them in image space. A ray
// from lens point l (unit disc) through pixel centre p is, at w = 1/depth, at image position
// p - l r(w), where r(w) = (s/2)(1 - F w) is the CoC radius: a straight line in (x, y, w), so a
// ray is marched in w from the nearest layer to the farthest. N-buffers skip stretches whose
// footprint holds no layer at the ray's depths; a crossing of a layer is bracketed between two
// steps and refined by binary search; every surface a ray crosses is composited front to back.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>

#include "deepimage/DofRays.h"
#include "deepimage/Error.h"
#include "deepimage/Fragment.h"
#include "dof/LensSamples.h"
#include "dof/NBuffers.h"
#include "dof/PeeledLayers.h"

namespace deepimage {
namespace {

using dof::NBuffers;
using dof::PeeledLayers;
using dof::PeeledTexel;
using dof::WRange;

constexpr int kMaxLayers = 16;
// N-buffer levels: squares up to 32 pixels, boxes up to 64 in four look-ups.
constexpr int kTopLevel = 5;
// A crossing whose two sides lie in pixels whose depths differ by more than this (relative) is
// the jump at a layer's silhouette, not a surface: rays pass behind it.
constexpr float kJump = 0.05f;

struct Ray {
  glm::vec2 base;  // image position at w = 0 (infinitely far)
  glm::vec2 dir;   // image motion per unit of w
  glm::vec2 at(float w) const { return base + dir * w; }
};

struct Counters {
  uint64_t steps = 0, hits = 0, truncated = 0;
};

class Tracer {
 public:
  Tracer(const PeeledLayers& layers, const NBuffers& nbuffers, const RaysOptions& options)
      : mLayers(layers), mN(nbuffers), mOptions(options) {
    // Just past the nearest and farthest layers, so that both are crossed, not touched.
    mStart = layers.nearestW * (1.0f + 1e-4f);
    mEnd = layers.farthestW * (1.0f - 1e-4f);
  }

  glm::vec4 trace(const Ray& ray, Counters& counters) const {
    const int k = mLayers.count;
    std::array<bool, kMaxLayers> front{};  // the ray is in front of layer i where it is
    float w = mStart;
    for (int i = 0; i < k; ++i) front[size_t(i)] = w >= texel(i, ray.at(w)).w;
    glm::vec4 acc(0.0f);
    const float speed = glm::length(ray.dir);
    // Start with strides of 4 pixels: the nearest layer is usually near, and starting at the top
    // level costs a halving a level. Strides lengthen again after two empty one-pixel steps.
    int level = std::min(2, mN.topLevel());
    int quiet = 0;
    std::array<WRange, kMaxLayers> ranges;
    struct Hit {
      float w;
      uint32_t rgba, hdr;
    };
    std::array<Hit, kMaxLayers> hits;
    for (int step = 0; w > mEnd; ++step) {
      if (step == mOptions.maxSteps) {
        ++counters.truncated;
        break;
      }
      ++counters.steps;
      const float dw = speed > 0.0f ? float(1 << level) / speed : INFINITY;
      const float w2 = std::max(w - dw, mEnd);
      const glm::vec2 a = ray.at(w), b = ray.at(w2);
      if (level > 0) {
        const glm::ivec2 lo = pixel(glm::min(a, b)), hi = pixel(glm::max(a, b));
        mN.bound(lo.x, lo.y, hi.x, hi.y, ranges.data());
        bool any = false;
        for (int i = 0; i < k; ++i) any = any || ranges[size_t(i)].overlaps(w2, w);
        if (any) {
          --level;  // something may be crossed here: look closer
          continue;
        }
        w = w2;  // nothing in this footprint at these depths: skip it, and try a longer stride
        for (int i = 0; i < k; ++i) front[size_t(i)] = w >= texel(i, b).w;
        level = std::min(level + 1, mN.topLevel());
        continue;
      }
      // A stride of at most a pixel: a layer crossed from in front to behind is refined.
      int found = 0;
      for (int i = 0; i < k; ++i) {
        const bool frontAfter = w2 >= texel(i, b).w;
        if (front[size_t(i)] && !frontAfter) {
          float inFront = w, behind = w2;
          for (int r = 0; r < mOptions.refinements; ++r) {
            const float mid = 0.5f * (inFront + behind);
            (mid >= texel(i, ray.at(mid)).w ? inFront : behind) = mid;
          }
          const PeeledTexel& back = texel(i, ray.at(behind));
          const PeeledTexel& fore = texel(i, ray.at(inFront));
          const bool samePixel = pixel(ray.at(behind)) == pixel(ray.at(inFront));
          if (samePixel || std::abs(back.w - fore.w) <= kJump * back.w)
            hits[size_t(found++)] = {behind, back.rgba, back.hdr};
        }
        front[size_t(i)] = frontAfter;
      }
      std::sort(hits.begin(), hits.begin() + found,
                [](const Hit& x, const Hit& y) { return x.w > y.w; });
      for (int h = 0; h < found && acc.a < 1.0f - 1e-6f; ++h) {
        const glm::vec4 c = dof::texelColour(hits[size_t(h)].rgba, hits[size_t(h)].hdr);
        acc += (1.0f - acc.a) * c.a * glm::vec4(glm::vec3(c), 1.0f);
        ++counters.hits;
      }
      if (acc.a >= 1.0f - 1e-6f) break;  // saturated: nothing behind shows
      w = w2;
      quiet = found == 0 ? quiet + 1 : 0;
      if (quiet >= 2) level = std::min(1, mN.topLevel());
    }
    return acc;
  }

 private:
  // Positions outside the image read its edge (clamp to edge): a wall reaching past the frame
  // keeps its colour there rather than turning into background.
  // Clamped in float first, then truncated: the same pixel as floor, without a libm call.
  glm::ivec2 pixel(glm::vec2 q) const {
    return {int(std::clamp(q.x, 0.0f, float(mLayers.width - 1))),
            int(std::clamp(q.y, 0.0f, float(mLayers.height - 1)))};
  }
  const PeeledTexel& texel(int layer, glm::vec2 q) const {
    const glm::ivec2 p = pixel(q);
    return mLayers.at(layer, p.x, p.y);
  }

  const PeeledLayers& mLayers;
  const NBuffers& mN;
  const RaysOptions& mOptions;
  float mStart = 0.0f, mEnd = 0.0f;
};

Image renderRaysInArena(const DeepImage& sorted, const ThinLens& lens, const RaysOptions& options,
                        RaysStats* stats) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const PeeledLayers layers = dof::peelLayers(sorted, options.layers, options.hdr);
  const NBuffers nbuffers(layers, kTopLevel);
  const auto t1 = Clock::now();

  const int w = sorted.width(), h = sorted.height();
  Image out(w, h);
  std::atomic<uint64_t> steps{0}, hits{0}, truncated{0};
  if (!layers.empty()) {
    // r(w) = (s/2)(1 - F w); s from the CoC diameter at 2F, which is s/2 (eq 8.6).
    const float F = lens.focusDistance();
    const float halfS = lens.cocDiameter(2.0f * F);
    const Tracer tracer(layers, nbuffers, options);
    tbb::parallel_for(0, h, [&](int y) {
      std::vector<glm::vec2> samples;
      Counters counters;
      for (int x = 0; x < w; ++x) {
        const glm::vec2 p(float(x) + 0.5f, float(y) + 0.5f);
        dof::lensSamples(uint64_t(y) * uint64_t(w) + uint64_t(x), options.rays, samples);
        glm::vec4 sum(0.0f);
        for (const glm::vec2 l : samples)
          sum += tracer.trace({p - l * halfS, l * (halfS * F)}, counters);
        out.at(x, y) = sum / float(options.rays);
      }
      steps += counters.steps;
      hits += counters.hits;
      truncated += counters.truncated;
    });
  }
  const auto t2 = Clock::now();
  if (stats) {
    stats->rays = uint64_t(w) * uint64_t(h) * uint64_t(options.rays);
    stats->steps = steps;
    stats->hits = hits;
    stats->truncated = truncated;
    stats->buildMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
    stats->traceMs = std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  return out;
}

}  // namespace

Image renderRays(const DeepImage& sorted, const ThinLens& lens, const RaysOptions& options,
                 RaysStats* stats) {
  if (options.layers < 1 || options.layers > kMaxLayers)
    throw Error("Rays: layers must be between 1 and " + std::to_string(kMaxLayers));
  if (options.rays < 1 || options.rays > 4096)
    throw Error("Rays: rays a pixel must be between 1 and 4096");
  if (options.maxSteps < 1 || options.refinements < 0 || options.refinements > 64)
    throw Error("Rays: needs at least one step and 0 to 64 refinements");
  if (options.threads < 0) throw Error("Rays: thread count must be positive");
  tbb::task_arena arena(options.threads > 0 ? options.threads
                                            : tbb::this_task_arena::max_concurrency());
  return arena.execute([&] { return renderRaysInArena(sorted, lens, options, stats); });
}

}  // namespace deepimage
