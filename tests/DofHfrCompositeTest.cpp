// HFR's compositing pass skips what cannot reach a pixel and works out each disc's geometry once
// (src/dof/HfrCoverage.h). This checks it against the plain pass of Algorithm 4, every disc of
// the 5x5 cells tested at every pixel, written out here as the oracle: the images must be equal
// bit for bit, on a scene with both pyramids, several levels, transparency and the image edges.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "DofTestScenes.h"
#include "deepimage/DofHfr.h"
#include "dof/HfrKernel.h"
#include "dof/HfrPyramid.h"

namespace deepimage {
namespace {

using dof::Disc;
using dof::HfrLevel;

bool plainLevel(const HfrLevel& level, bool bottom, bool top, const ThinLens& lens,
                const dof::HfrKernel& kernel, int width, int height, int px, int py,
                glm::vec4& dst) {
  const float side = level.cellSide();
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
        if (d2 >= radius * radius) continue;
        const float blend = dof::levelBlend(radius / side, 0.5f, bottom, top);
        if (blend <= 0.0f) continue;
        const dof::WorkDisc disc = dof::unpack(packed, origin, side);
        const float alpha = disc.weight * kernel.rampTable(std::sqrt(d2) / radius) * blend /
                            kernel.discCount(radius, dl, dt, dr, db);
        const float s = std::min(1.0f - dst.a, alpha * disc.rgba.a);
        dst += s * glm::vec4(glm::vec3(disc.rgba), 1.0f);
        if (dst.a >= 1.0f - 1e-6f) return false;
      }
  return true;
}

TEST(DofHfrComposite, EqualsThePlainPassBitForBit) {
  constexpr int w = 72, h = 40;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> depth(0.3f, 6.0f);
  std::vector<std::vector<Fragment>> lists(size_t(w * h));
  for (auto& list : lists) {
    const int n = int(rng() % 5);
    for (int i = 0; i < n; ++i) {
      const uint32_t alpha = i == n - 1 ? 0xffu : 0x40u + uint32_t(rng() % 0xc0u);
      list.push_back({uint32_t(rng() & 0x00ffffffu) | (alpha << 24), depth(rng)});
    }
  }
  const DeepImage deep =
      test::makeDofDeep(w, h, [&](int x, int y) { return lists[size_t(y * w + x)]; });
  const ThinLens lens = test::dofLensFor(9.0f, 6.0f, h);  // about -6 at 0.3: both pyramids
  const HfrOptions options;
  const dof::HfrPyramids pyramids = dof::buildHfrPyramids(deep, lens, options);
  ASSERT_GE(pyramids.foreground.size(), 2u);
  ASSERT_GE(pyramids.background.size(), 2u);
  const dof::HfrKernel kernel(1.5f);
  const Image fast = renderHfr(deep, lens, options);
  const auto& fg = pyramids.foreground;
  const auto& bg = pyramids.background;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      glm::vec4 dst(0.0f);
      bool open = true;
      for (size_t i = fg.size(); open && i-- > 0;)
        open = plainLevel(fg[i], false, i + 1 == fg.size(), lens, kernel, w, h, x, y, dst);
      if (open) open = plainLevel(pyramids.centre, true, false, lens, kernel, w, h, x, y, dst);
      for (size_t i = 0; open && i < bg.size(); ++i)
        open = plainLevel(bg[i], false, i + 1 == bg.size(), lens, kernel, w, h, x, y, dst);
      ASSERT_EQ(fast.at(x, y), dst) << x << "," << y;
    }
}

}  // namespace
}  // namespace deepimage
