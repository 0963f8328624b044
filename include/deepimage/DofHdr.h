#pragma once
// Bright light for depth of field (issue 20, item 5): colour above 1 reaches the DoF methods
// without touching the 8-byte fragment or the OIT path. A material's `emission` (Scene.h)
// brightens its shaded colour in linear light; a DoF capture that asks for it renders the
// scene a second time with every colour black but the emissive ones' (emissionScene), and keeps
// each fragment's extra light, beyond its 8-bit colour, in a side stream of RGB9E5 words beside
// the fragments (sorted with them). docs/DOF.md.
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"

namespace deepimage {

// The shared-exponent format of EXT_texture_shared_exponent: 9-bit mantissas, a 5-bit exponent
// (bias 15). Non-negative; values over 65408 clamp to it.
uint32_t packRgb9e5(glm::vec3 rgb);
glm::vec3 unpackRgb9e5(uint32_t v);

// The largest Material::emission of the scene (1 when nothing emits).
float largestEmission(const Scene& scene);

// The scene whose images are the extra light alone, divided by `scale` (the largest emission
// minus 1, so that it fits in 8 bits): every material black with its alpha kept, but emissive
// ones, theirs scaled by (emission - 1) / scale in linear light; the background transparent
// black. The extra is linear in colour at fixed alpha, so an image of it adds to the 8-bit one.
Scene emissionScene(const Scene& scene, float* scale);

// A sorted deep image and, when the scene emits, each fragment's extra linear straight RGB
// (packRgb9e5) at the same index: colour = unpackSrgb8Alpha8(rgba).rgb + unpackRgb9e5(hdr[i]).
struct DofDeepImage {
  DeepImage deep;
  std::vector<uint32_t> hdr;  // empty: nothing emits
};

// Both passes through the rasterizer in primitive order (DeepImageCapture), paired fragment by
// fragment, then sorted together. Throws Error when the passes disagree (they cannot: the same
// geometry rasterizes the same).
DofDeepImage captureHdrDeepImage(const Scene& scene, const View& view,
                                 const RasterOptions& options);

// What a PNG of an HDR image shows: Reinhard's extended operator (Reinhard et al. 2002, eq 4)
// on each pixel's luminance (Rec. 709 weights), white at the image's largest luminance, the
// colour scaled with it; linear premultiplied in and out, alpha kept. An image with nothing
// above 1 is left as it is.
void toneMapForDisplay(Image& image);

}  // namespace deepimage
