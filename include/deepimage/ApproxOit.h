#pragma once
// Approximate order-independent transparency (issue 21), on the CPU, beside the exact resolve so
// that each can be measured against the exact answer of the same capture. Every method reads a
// pixel's fragments in ARRIVAL ORDER (the order the rasterizer delivered them, which is primitive
// order: CaptureSink.h), because that is what a GPU implementation sees; the linearized LFB keeps
// that order, linked lists reverse it. Colour is composited in linear light, premultiplied, over
// the background, like compositeOver (Composite.h). docs/APPROX.md gives each method's equations.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"
#include "deepimage/Scene.h"

namespace deepimage {

enum class ApproxMethod {
  Wboit,     // weighted blended OIT (McGuire and Bavoil 2013)
  Mlab,      // multi-layer alpha blending (Salvi and Vaidyanathan 2014)
  KBuffer,   // the nearest k fragments sorted, the rest blended in arrival order behind them
  Adaptive,  // adaptive transparency (Salvi et al. 2011): a visibility function of n nodes
  Moments    // moment-based OIT (Munstermann et al. 2018): power or trigonometric moments
};

// McGuire and Bavoil's depth weights, by their equation number in the paper (eq 7-10).
enum class WboitWeight { Eq7, Eq8, Eq9, Eq10 };

struct ApproxTechnique {
  ApproxMethod method = ApproxMethod::Wboit;
  uint32_t k = 4;  // MLAB: layers; k-buffer: fragments kept; AT: nodes; MBOIT: moments
  // MBOIT: k = 4, 6 or 8 power moments, or (trigonometric) k = 2, 3 or 4 complex trigonometric
  // moments (2k real numbers).
  bool trigonometric = false;
  WboitWeight weight = WboitWeight::Eq7;
  // Eq 10 and MBOIT (which warps depth logarithmically over it): the depth range its window-space
  // depth is taken over (eye-space distances).
  float nearPlane = 0.1f;
  float farPlane = 100.0f;

  std::string name() const;  // "WBOIT:weight=eq7", "MLAB:k=4", "KBUFFER:k=8", "AT:nodes=8",
                             // "MBOIT:moments=4", "MBOIT:trig=3"
  // The bytes per pixel a GPU implementation keeps between passes (the formats in APPROX.md).
  uint32_t memoryPerPixel() const;
  uint32_t geometryPasses() const;  // passes over the scene's geometry, not counting the resolve
  bool orderDependent() const;      // whether the image depends on the arrival order
};

// Whether a --technique string names an approximation (WBOIT, MLAB, KBUFFER, AT or MBOIT, with or
// without parameters), so that a caller can route it here instead of to parseTechnique.
bool isApproxTechnique(const std::string& text);
// "WBOIT[:weight=eq7|eq8|eq9|eq10]", "MLAB[:k=N]", "KBUFFER[:k=N]", "AT[:nodes=N]",
// "MBOIT[:moments=4|6|8]", "MBOIT:trig=2|3|4",
// case-insensitive; k and nodes in 1..64. Throws Error naming the bad part.
ApproxTechnique parseApproxTechnique(const std::string& text);
// The set the benchmark runs: WBOIT eq7-eq10, MLAB k=4 and 8, KBUFFER k=4, 8 and 16, AT nodes=4,
// 8 and 16, MBOIT moments=4, 6 and 8 and trig=2, 3 and 4.
std::vector<ApproxTechnique> allApproxTechniques();

// One pixel: its fragments in arrival order, composited over the (premultiplied) background.
glm::vec4 resolveApproxPixel(const ApproxTechnique& technique, std::span<const Fragment> arrival,
                             glm::vec4 background);

// Every pixel of a deep image whose pixels hold their fragments in arrival order (as the
// linearized LFB exports them), in parallel over pixels; the same image for any thread count.
Image resolveApprox(const DeepImage& arrival, glm::vec4 background,
                    const ApproxTechnique& technique);

// The scene with its primitive order reversed (instances, and each mesh's triangles), so that
// every pixel receives its fragments in the opposite order: how the order-dependent methods are
// measured (`bench --table approx`'s reversed columns).
Scene reversePrimitiveOrder(Scene scene);

}  // namespace deepimage
