#include "deepimage/DepthComplexity.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <fstream>

#include "deepimage/AtomicFile.h"
#include "deepimage/Error.h"
#include "deepimage/Lfb.h"
#include "deepimage/Srgb.h"

namespace deepimage {

void DepthComplexityCounter::beginPass(int, int width, int height) {
  mWidth = width;
  mHeight = height;
  mCounts.assign(size_t(width) * size_t(height), 0);
}

// A pixel belongs to one thread per pass (CaptureSink.h): plain increments do.
void DepthComplexityCounter::capture(int, std::span<const PixelFragment> batch) {
  for (const PixelFragment& f : batch) ++mCounts[f.pixel];
}

void DepthComplexityCounter::countRuns(int, std::span<const PixelRun> runs) {
  for (const PixelRun& run : runs)
    for (uint32_t i = 0; i < run.length; ++i) ++mCounts[run.first + i];
}

std::vector<uint32_t> pixelCounts(const DeepImage& image) {
  std::vector<uint32_t> counts(image.pixelCount());
  for (size_t p = 0; p < counts.size(); ++p) counts[p] = image.count(p);
  return counts;
}

std::vector<uint32_t> pixelCounts(const Lfb& lfb) {
  std::vector<uint32_t> counts(lfb.pixelCount());
  for (size_t p = 0; p < counts.size(); ++p) counts[p] = lfb.count(p);
  return counts;
}

DepthComplexity summarizeDepthComplexity(std::span<const uint32_t> counts) {
  DepthComplexity dc;
  for (uint32_t n : counts) {
    dc.totalFragments += n;
    dc.peak = std::max(dc.peak, n);
    dc.coveredPixels += n > 0;
  }
  dc.meanOverCovered = dc.coveredPixels ? double(dc.totalFragments) / double(dc.coveredPixels) : 0;
  return dc;
}

std::vector<uint64_t> depthHistogram(std::span<const uint32_t> counts) {
  uint32_t peak = 0;
  for (uint32_t n : counts) peak = std::max(peak, n);
  std::vector<uint64_t> histogram(size_t(peak) + 1, 0);
  for (uint32_t n : counts) ++histogram[n];
  return histogram;
}

void writeHistogramCsv(const std::filesystem::path& path, std::span<const uint64_t> histogram) {
  io::writeAtomically(path, [&](const std::filesystem::path& temp) {
    std::ofstream out(temp);
    if (!out) throw FileError(path.string(), "cannot open for writing");
    errno = 0;
    out << "depth_complexity,pixels\n";
    for (size_t n = 0; n < histogram.size(); ++n)
      if (histogram[n]) out << n << ',' << histogram[n] << '\n';
    out.flush();
    if (!out) throw FileError(path.string(), "cannot write: " + io::systemReason("write failed"));
  });
}

namespace {

// A perceptually ordered ramp: dark blue, cyan, green, yellow, red.
glm::vec3 ramp(float t) {
  static const glm::vec3 kStops[] = {{0.05f, 0.05f, 0.45f},
                                     {0.0f, 0.65f, 0.9f},
                                     {0.1f, 0.8f, 0.2f},
                                     {0.95f, 0.9f, 0.1f},
                                     {0.9f, 0.1f, 0.05f}};
  constexpr int kLast = int(std::size(kStops)) - 1;
  const float x = std::clamp(t, 0.0f, 1.0f) * float(kLast);
  const int i = std::min(int(x), kLast - 1);
  return glm::mix(kStops[i], kStops[i + 1], x - float(i));
}

}  // namespace

Image depthComplexityImage(std::span<const uint32_t> counts, int width, int height,
                           uint32_t scale) {
  if (counts.size() != size_t(width) * size_t(height))
    throw Error("depth complexity image: counts do not match the size");
  if (scale == 0)
    for (uint32_t n : counts) scale = std::max(scale, n);
  // The ramp is display colour; images hold linear light (a PNG encodes it back).
  Image image(width, height, glm::vec4(0, 0, 0, 1));
  for (size_t p = 0; p < counts.size(); ++p) {
    const uint32_t n = counts[p];
    if (n == 0) continue;
    image.pixels[p] =
        n > scale ? glm::vec4(1.0f)
                  : glm::vec4(srgbToLinear(ramp(float(n) / float(std::max(scale, 1u)))), 1);
  }
  return image;
}

}  // namespace deepimage
