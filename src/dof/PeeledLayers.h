#pragma once
// The first k fragments of every sorted list, as k full-screen layers: what k passes of depth
// peeling would give (thesis section 8.6: Rays and Layers both peel 4 times). Rays and Layers
// read these; HFR takes every fragment.
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <vector>

#include "deepimage/DeepImage.h"

namespace deepimage::dof {

struct PeeledTexel {
  float w = 0.0f;     // 1 / eye-space depth; 0 where the layer is empty (infinitely far)
  uint32_t rgba = 0;  // the fragment's colour word (Fragment.h)
  uint32_t hdr = 0;   // its extra light beyond 8 bits (RGB9E5, DofHdr.h); 0: none
};

// The texel's linear colour, straight alpha: the 8-bit colour plus the extra light.
glm::vec4 texelColour(uint32_t rgba, uint32_t hdr);

struct PeeledLayers {
  int width = 0, height = 0, count = 0;
  std::vector<PeeledTexel> texels;  // layer-major within a pixel: [pixel * count + layer]
  float nearestW = 0.0f;            // the largest w of any texel (0: every layer empty)
  float farthestW = 0.0f;           // the smallest nonzero w

  const PeeledTexel& at(int layer, int x, int y) const {
    return texels[(size_t(y) * size_t(width) + size_t(x)) * size_t(count) + size_t(layer)];
  }
  bool empty() const { return nearestW == 0.0f; }
};

// `sorted` front to back per pixel (DeepImage::sortPixels); throws deepimage::Error otherwise.
// `hdr`: empty, or each fragment's extra light at its index (DofDeepImage::hdr).
PeeledLayers peelLayers(const DeepImage& sorted, int layers, std::span<const uint32_t> hdr = {});

}  // namespace deepimage::dof
