#pragma once
// Small hand-built deep images and lenses for the depth-of-field tests.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Fragment.h"
#include "deepimage/Image.h"
#include "deepimage/ThinLens.h"

namespace deepimage::test {

// One list per pixel from a function giving each pixel's fragments, then sorted.
template <typename PixelFragments>
DeepImage makeDofDeep(int w, int h, PixelFragments fragmentsAt) {
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> fragments;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      for (const Fragment& f : fragmentsAt(x, y)) fragments.push_back(f);
      offsets.push_back(fragments.size());
    }
  DeepImage image(w, h, std::move(offsets), std::move(fragments));
  image.sortPixels();
  return image;
}

// A lens whose CoC radius is `radius` pixels at depth u for an image `height` pixels high:
// F = 1, fov 90 (tan 45 = 1), so r = A height (u - 1) / (4 u) (eq 8.7) and A follows.
inline ThinLens dofLensFor(float radius, float u, int height) {
  const float aperture = std::abs(radius) * 4.0f * u / (float(height) * std::abs(u - 1.0f));
  return ThinLens({.apertureDiameter = aperture, .focusDistance = 1.0f}, 90.0f, height);
}

// Two opaque planes: a near one (depth 0.5, CoC radius -4) over the left half, a far one
// (depth 2, radius +2) everywhere, focus between them.
inline constexpr int kTwoPlaneWidth = 64, kTwoPlaneHeight = 48;
inline constexpr uint32_t kNearColour = 0xffc04020u, kFarColour = 0xff40c080u;
inline DeepImage twoPlanes() {
  return makeDofDeep(kTwoPlaneWidth, kTwoPlaneHeight, [](int x, int) {
    std::vector<Fragment> f{{kFarColour, 2.0f}};
    if (x < kTwoPlaneWidth / 2) f.push_back({kNearColour, 0.5f});
    return f;
  });
}
inline ThinLens twoPlaneLens() {
  return dofLensFor(4.0f, 0.5f, kTwoPlaneHeight);
}

// How far two renders of twoPlanes() are apart: the mean absolute difference over pixels and
// channels, and the largest difference more than 6 pixels from the near plane's edge.
struct TwoPlaneDistance {
  double mean = 0.0;
  float awayFromEdge = 0.0f;
};
inline TwoPlaneDistance twoPlaneDistance(const Image& a, const Image& b) {
  TwoPlaneDistance out;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 4; ++c) {
        const float d = std::abs(a.at(x, y)[c] - b.at(x, y)[c]);
        out.mean += double(d);
        if (std::abs(x - kTwoPlaneWidth / 2) > 6) out.awayFromEdge = std::max(out.awayFromEdge, d);
      }
  out.mean /= 4.0 * double(a.pixels.size());
  std::printf("two planes: mean distance %.5f, %.5f away from the edge\n", out.mean,
              double(out.awayFromEdge));
  return out;
}

// The in-focus test's scene: an opaque plane of random colours at depth 1 in front of a green
// one at depth 4; `colours` holds each pixel's front colour (row-major).
struct FocusPlaneScene {
  std::vector<uint32_t> colours;
  DeepImage deep;
};
inline FocusPlaneScene focusPlaneOverGreen(int w, int h) {
  std::mt19937 rng(7);
  std::vector<uint32_t> colours(size_t(w * h));
  for (uint32_t& c : colours) c = (rng() & 0x00ffffffu) | 0xff000000u;
  DeepImage deep = makeDofDeep(w, h, [&](int x, int y) {
    return std::vector<Fragment>{{colours[size_t(y * w + x)], 1.0f}, {0xff00ff00u, 4.0f}};
  });
  return {std::move(colours), std::move(deep)};
}

// One opaque fragment of `colour` at depth u in every pixel.
inline DeepImage constantWall(int w, int h, uint32_t colour, float u) {
  return makeDofDeep(w, h, [&](int, int) { return std::vector<Fragment>{{colour, u}}; });
}

// A single white fragment at depth u in pixel (x, y), nothing elsewhere.
inline DeepImage brightPoint(int w, int h, int px, int py, float u) {
  return makeDofDeep(w, h, [&](int x, int y) {
    return x == px && y == py ? std::vector<Fragment>{{0xffffffffu, u}} : std::vector<Fragment>{};
  });
}

}  // namespace deepimage::test
