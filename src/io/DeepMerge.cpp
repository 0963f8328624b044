// Deep pixels in float, by OpenEXR's rules: one pixel flattened, and several files merged into
// one (the compositor's first step with the layers of a shot).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <string>
#include <vector>

#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "io/VolumeSamples.h"

namespace deepimage {
namespace {

// A pixel splits into at most this many pieces: n overlapping volumes make about n^2.
constexpr uint64_t kMaxPiecesPerPixel = uint64_t(1) << 24;

bool inFileOrder(std::span<const DeepSample> samples) {
  for (size_t i = 0; i < samples.size(); ++i) {
    if (samples[i].isVolume()) return false;
    if (i && samples[i].front < samples[i - 1].front) return false;
  }
  return true;
}

// `under`, nearest first, then over the background (as UnderAccumulator, in premultiplied
// float).
glm::vec4 composite(std::span<const DeepSample> sorted, glm::vec4 background) {
  glm::vec3 colour(0.0f);
  float visibility = 1.0f;
  for (const DeepSample& s : sorted) {
    colour += glm::vec3(s.r, s.g, s.b) * visibility;
    visibility *= 1.0f - s.a;
  }
  return {colour + glm::vec3(background) * visibility, 1.0f - visibility * (1.0f - background.a)};
}

}  // namespace

glm::vec4 flattenSamples(std::span<const DeepSample> samples, glm::vec4 background) {
  if (inFileOrder(samples)) return composite(samples, background);
  std::vector<DeepSample> v(samples.begin(), samples.end());
  if (std::any_of(v.begin(), v.end(), [](const DeepSample& s) { return s.isVolume(); }))
    v = io::tidyVolumeSamples(v, kMaxPiecesPerPixel);
  io::sortSamples(v);
  return composite(v, background);
}

DeepSamples mergeDeep(std::span<const DeepSamples> inputs) {
  DeepSamples out;
  if (inputs.empty()) return out;
  out.halfColour = true;
  for (const DeepSamples& in : inputs) {
    out.dataWindow = unionOf(out.dataWindow, in.dataWindow);
    out.displayWindow = unionOf(out.displayWindow, in.displayWindow);
    out.halfColour = out.halfColour && in.halfColour;
  }
  const PixelWindow& dw = out.dataWindow;
  if (dw.width64() > kDeepExrMaxDimension || dw.height64() > kDeepExrMaxDimension)
    throw Error("merge: the union of the data windows, " + describe(dw) + ", is over " +
                std::to_string(kDeepExrMaxDimension) + " pixels on a side");
  const size_t w = size_t(dw.width());
  const size_t h = size_t(dw.height());

  // Each row merged on its own, then the rows joined.
  std::vector<std::vector<DeepSample>> rows(h);
  std::vector<std::vector<uint32_t>> rowCounts(h);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, h), [&](auto range) {
    std::vector<DeepSample> pixel;
    for (size_t r = range.begin(); r != range.end(); ++r) {
      const int y = dw.minY + int(r);
      rowCounts[r].assign(w, 0);
      for (size_t c = 0; c < w; ++c) {
        const int x = dw.minX + int(c);
        pixel.clear();
        for (const DeepSamples& in : inputs) {
          if (!in.dataWindow.contains(x, y)) continue;
          const size_t p = size_t(y - in.dataWindow.minY) * size_t(in.dataWindow.width()) +
                           size_t(x - in.dataWindow.minX);
          const auto list = in.pixel(p);
          pixel.insert(pixel.end(), list.begin(), list.end());
        }
        if (pixel.empty()) continue;
        try {
          pixel = io::tidyDeepPixel(std::move(pixel), kMaxPiecesPerPixel);
        } catch (const std::length_error&) {
          throw Error("merge: the volume samples of pixel (" + std::to_string(x) + ", " +
                      std::to_string(y) + ") split into more than " +
                      std::to_string(kMaxPiecesPerPixel) + " pieces");
        }
        rowCounts[r][c] = uint32_t(pixel.size());
        rows[r].insert(rows[r].end(), pixel.begin(), pixel.end());
      }
    }
  });
  out.offsets.assign(w * h + 1, 0);
  uint64_t total = 0;
  for (size_t r = 0; r < h; ++r) {
    for (size_t c = 0; c < w; ++c) out.offsets[r * w + c + 1] = total += rowCounts[r][c];
  }
  out.samples.reserve(size_t(total));
  for (auto& row : rows) {
    out.samples.insert(out.samples.end(), row.begin(), row.end());
    std::vector<DeepSample>().swap(row);
  }
  return out;
}

}  // namespace deepimage
