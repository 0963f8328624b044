// HDR colour for depth of field (include/deepimage/DofHdr.h).
#include "deepimage/DofHdr.h"

#include <algorithm>
#include <cmath>

#include "deepimage/Error.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/Srgb.h"

namespace deepimage {
namespace {

constexpr int kMantissaBits = 9;
constexpr int kBias = 15;
constexpr int kMaxExponent = 31;
constexpr float kLargest = float(511.0 / 512.0 * 65536.0);  // (2^9 - 1) / 2^9 * 2^(31 - 15)

}  // namespace

uint32_t packRgb9e5(glm::vec3 rgb) {
  const glm::vec3 c = glm::clamp(rgb, glm::vec3(0.0f), glm::vec3(kLargest));
  const float largest = std::max({c.r, c.g, c.b});
  if (!(largest > 0.0f)) return 0;
  int exponent = std::max(-kBias - 1, int(std::floor(std::log2(largest)))) + 1 + kBias;
  double scale = std::exp2(double(exponent - kBias - kMantissaBits));
  if (std::floor(double(largest) / scale + 0.5) >= double(1 << kMantissaBits)) {
    ++exponent;
    scale *= 2.0;
  }
  exponent = std::min(exponent, kMaxExponent);
  uint32_t m[3];
  for (int i = 0; i < 3; ++i)
    m[i] = std::min<uint32_t>(uint32_t(std::floor(double(c[i]) / scale + 0.5)), 511u);
  return m[0] | (m[1] << 9) | (m[2] << 18) | (uint32_t(exponent) << 27);
}

glm::vec3 unpackRgb9e5(uint32_t v) {
  const float scale = float(std::exp2(double(int(v >> 27) - kBias - kMantissaBits)));
  return glm::vec3(float(v & 511u), float((v >> 9) & 511u), float((v >> 18) & 511u)) * scale;
}

float largestEmission(const Scene& scene) {
  float largest = 1.0f;
  for (const Material& m : scene.materials) largest = std::max(largest, m.emission);
  return largest;
}

Scene emissionScene(const Scene& scene, float* scale) {
  const float s = largestEmission(scene) - 1.0f;
  Scene out = scene;
  out.background = glm::vec4(0.0f);
  for (Material& m : out.materials) {
    const float share = s > 0.0f ? (m.emission - 1.0f) / s : 0.0f;
    const glm::vec3 linear = srgbToLinear(glm::vec3(m.baseColor)) * share;
    m.baseColor =
        glm::vec4(float(linearToSrgb(double(linear.r))), float(linearToSrgb(double(linear.g))),
                  float(linearToSrgb(double(linear.b))), m.baseColor.a);
    m.emission = 1.0f;
  }
  if (scale) *scale = s;
  return out;
}

DofDeepImage captureHdrDeepImage(const Scene& scene, const View& view,
                                 const RasterOptions& options) {
  DofDeepImage out;
  DeepImageCapture capture;
  rasterize(scene, view, options, capture);
  out.deep = capture.finish();
  float scale = 0.0f;
  const Scene emissive = emissionScene(scene, &scale);
  if (scale > 0.0f) {
    RasterOptions quiet = options;
    quiet.progress = nullptr;
    rasterize(emissive, view, quiet, capture);
    const DeepImage extra = capture.finish();
    if (extra.offsets() != out.deep.offsets())
      throw Error("HDR capture: the emission pass gave other fragments than the colour pass");
    const std::vector<Fragment>& a = out.deep.fragments();
    const std::vector<Fragment>& b = extra.fragments();
    out.hdr.resize(a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      if (a[i].depth != b[i].depth)
        throw Error("HDR capture: the emission pass gave other fragments than the colour pass");
      const uint32_t rgb = b[i].rgba & 0x00ffffffu;
      out.hdr[i] = rgb ? packRgb9e5(glm::vec3(unpackSrgb8Alpha8(b[i].rgba)) * scale) : 0u;
    }
    out.deep.sortPixels(out.hdr);
  } else {
    out.deep.sortPixels();
  }
  return out;
}

void toneMapForDisplay(Image& image) {
  auto luminance = [](glm::vec4 p) { return 0.2126f * p.r + 0.7152f * p.g + 0.0722f * p.b; };
  float white = 0.0f, brightest = 0.0f;
  for (const glm::vec4& p : image.pixels) {
    white = std::max(white, luminance(p));
    brightest = std::max({brightest, p.r, p.g, p.b});
  }
  if (!(brightest > 1.0f)) return;
  const float white2 = white * white;
  for (glm::vec4& p : image.pixels) {
    const float l = luminance(p);
    if (!(l > 0.0f)) continue;
    const float mapped = l * (1.0f + l / white2) / (1.0f + l);
    const glm::vec3 rgb = glm::min(glm::vec3(p) * (mapped / l), glm::vec3(p.a));
    p = glm::vec4(rgb, p.a);
  }
}

}  // namespace deepimage
