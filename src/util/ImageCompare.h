#pragma once
// Image comparison: the comparison part of the util layer (timing, statistics, comparison) that
// the CLI (`deepimage compare`), the benchmarks and the tests share. Every metric reads
// premultiplied RGBA in [0, 1], the colour a viewer sees over black; see docs/COMPARE.md.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "deepimage/Image.h"

namespace deepimage::util {

struct CompareOptions {
  // A pixel counts as different when a channel differs by more than this (default 2/255).
  double threshold = 2.0 / 255.0;
};

struct ImageDifference {
  int width = 0;
  int height = 0;
  // ImageMagick 6's `compare -metric fuzz` ("mean colour distance", thesis Fig 7.20): the root of
  // the mean over pixels and R, G, B of the squared premultiplied difference; alpha is not a
  // channel of its own. ImageMagick 6 gives RMSE the same value, and so do we.
  double fuzz = 0.0;
  double rmse = 0.0;
  double mse = 0.0;
  // 10 log10(1 / mse) on [0, 1] colour, as ImageMagick's PSNR; +infinity for equal images.
  double psnr = 0.0;
  // Mean SSIM (Wang et al. 2004) over R, G and B separately, then averaged; windows lie wholly
  // inside the image. NaN when a side is under the 11-pixel window.
  double ssim = 0.0;
  double maxDifference = 0.0;  // the largest channel difference, alpha included
  uint64_t pixelsOver = 0;     // pixels with a channel (alpha included) over the threshold
  double shareOver = 0.0;      // pixelsOver / pixel count
};

// The metric names `deepimage compare --metric` accepts, in the order it prints them.
const std::vector<std::string>& metricNames();
// One metric of a comparison by name; throws Error for an unknown name.
double metricValue(const ImageDifference& d, const std::string& name);

// Both images premultiplied and the same size (throws Error otherwise).
ImageDifference compareImages(const Image& a, const Image& b, const CompareOptions& options = {});

struct SsimOptions {
  int window = 11;  // side of the Gaussian window, odd
  double sigma = 1.5;
  double k1 = 0.01;
  double k2 = 0.03;
  double dynamicRange = 1.0;  // L: colour is on [0, 1]
};
// Mean SSIM of one channel (0 R, 1 G, 2 B, 3 A) over the windows inside the image.
double ssimChannel(const Image& a, const Image& b, int channel, const SsimOptions& options = {});

// |a - b| per premultiplied colour channel times scale, opaque: what `--diff` writes.
Image differenceImage(const Image& a, const Image& b, float scale = 1.0f);

// Pixel by pixel agreement of an image with its reference: the one comparison the benchmarks
// and the tests use for "how many pixels agree" (a pixel agrees when every channel, alpha
// included, differs by at most the tolerance plus kFloatSlack; identical means bit-equal).
inline constexpr float kFloatSlack = 1e-5f;  // float rounding on top of a tolerance of k/255
struct PixelAgreement {
  uint64_t pixels = 0;     // 0 when the sizes differ (then nothing agrees)
  uint64_t within = 0;     // pixels within the tolerance
  uint64_t identical = 0;  // pixels bit-identical
  float maxDifference = 0.0f;
  double withinShare() const { return pixels ? double(within) / double(pixels) : 0.0; }
  double identicalShare() const { return pixels ? double(identical) / double(pixels) : 0.0; }
};
PixelAgreement pixelAgreement(const Image& expected, const Image& actual, float tolerance);

// Where a failed comparison leaves its images: the folder DEEPIMAGE_TEST_IMAGES names, or
// empty (write nothing) when it is unset or empty.
std::filesystem::path failureImageFolder();
// Writes name.expected.exr, name.actual.exr and name.diff.png (|expected - actual| scaled so
// the largest difference is white) into folder, creating it; returns the paths written.
// Throws FileError naming what could not be written.
std::vector<std::filesystem::path> writeComparisonImages(const std::filesystem::path& folder,
                                                         const std::string& name,
                                                         const Image& expected,
                                                         const Image& actual);

// An image file as the metrics read it, its values as stored: a PNG's sRGB codes / 255 with
// their straight alpha multiplied out (as ImageMagick measures a PNG), a flat EXR's linear
// premultiplied values. Throws FileError naming the file.
Image readPremultiplied(const std::filesystem::path& path);

}  // namespace deepimage::util
