#include "util/ImageCompare.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"

namespace deepimage::util {
namespace {

void requireSameSize(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    throw Error("images differ in size: " + std::to_string(a.width) + "x" +
                std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                std::to_string(b.height));
}

// The normalised 1-D Gaussian; the 2-D window is its outer product (also of sum 1).
std::vector<double> gaussian(int size, double sigma) {
  std::vector<double> w(static_cast<size_t>(size));
  const double centre = (size - 1) / 2.0;
  double sum = 0.0;
  for (int i = 0; i < size; ++i) {
    const double d = i - centre;
    w[size_t(i)] = std::exp(-d * d / (2.0 * sigma * sigma));
    sum += w[size_t(i)];
  }
  for (double& v : w) v /= sum;
  return w;
}

}  // namespace

const std::vector<std::string>& metricNames() {
  static const std::vector<std::string> names{"fuzz", "rmse", "mse",       "psnr",
                                              "ssim", "max",  "share-over"};
  return names;
}

double metricValue(const ImageDifference& d, const std::string& name) {
  if (name == "fuzz") return d.fuzz;
  if (name == "rmse") return d.rmse;
  if (name == "mse") return d.mse;
  if (name == "psnr") return d.psnr;
  if (name == "ssim") return d.ssim;
  if (name == "max") return d.maxDifference;
  if (name == "share-over") return d.shareOver;
  std::string known;
  for (const std::string& n : metricNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown metric '" + name + "' (known: " + known + ")");
}

ImageDifference compareImages(const Image& a, const Image& b, const CompareOptions& options) {
  requireSameSize(a, b);
  ImageDifference d;
  d.width = a.width;
  d.height = a.height;
  double sum = 0.0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::dvec4 diff = glm::abs(glm::dvec4(a.pixels[i]) - glm::dvec4(b.pixels[i]));
    sum += diff.r * diff.r + diff.g * diff.g + diff.b * diff.b;
    const double largest = std::max({diff.r, diff.g, diff.b, diff.a});
    d.maxDifference = std::max(d.maxDifference, largest);
    // A hair of slack: 8-bit steps read back as floats must not tip "exactly 2/255" over.
    if (largest > options.threshold + 1e-6) ++d.pixelsOver;
  }
  const double count = double(a.pixels.size());
  d.mse = count > 0 ? sum / (3.0 * count) : 0.0;
  d.rmse = std::sqrt(d.mse);
  d.fuzz = d.rmse;
  d.psnr = d.mse > 0 ? 10.0 * std::log10(1.0 / d.mse) : std::numeric_limits<double>::infinity();
  d.shareOver = count > 0 ? double(d.pixelsOver) / count : 0.0;
  d.ssim = (ssimChannel(a, b, 0) + ssimChannel(a, b, 1) + ssimChannel(a, b, 2)) / 3.0;
  return d;
}

double ssimChannel(const Image& a, const Image& b, int channel, const SsimOptions& o) {
  requireSameSize(a, b);
  const int n = o.window;
  if (n < 1 || n % 2 == 0) throw Error("SSIM window must be odd and positive");
  if (a.width < n || a.height < n) return std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> w = gaussian(n, o.sigma);
  const int ow = a.width - n + 1;  // windows wholly inside the image ("valid")
  const int oh = a.height - n + 1;
  // Horizontal pass of the five local sums (x, y, x^2, y^2, xy) for every row.
  const size_t rowStride = size_t(ow);
  std::vector<double> h(5 * rowStride * size_t(a.height));
  auto hAt = [&](int q, int y, int x) -> double& {
    return h[(size_t(q) * size_t(a.height) + size_t(y)) * rowStride + size_t(x)];
  };
  tbb::parallel_for(0, a.height, [&](int y) {
    for (int x = 0; x < ow; ++x) {
      double s[5] = {0, 0, 0, 0, 0};
      for (int k = 0; k < n; ++k) {
        const double u = a.at(x + k, y)[channel];
        const double v = b.at(x + k, y)[channel];
        const double wk = w[size_t(k)];
        s[0] += wk * u;
        s[1] += wk * v;
        s[2] += wk * u * u;
        s[3] += wk * v * v;
        s[4] += wk * u * v;
      }
      for (int q = 0; q < 5; ++q) hAt(q, y, x) = s[q];
    }
  });
  const double c1 = (o.k1 * o.dynamicRange) * (o.k1 * o.dynamicRange);
  const double c2 = (o.k2 * o.dynamicRange) * (o.k2 * o.dynamicRange);
  // Rows in parallel, summed in row order afterwards: the same total for any thread count.
  std::vector<double> rowSums(size_t(oh), 0.0);
  tbb::parallel_for(0, oh, [&](int y) {
    double rowSum = 0.0;
    for (int x = 0; x < ow; ++x) {
      double s[5] = {0, 0, 0, 0, 0};
      for (int k = 0; k < n; ++k)
        for (int q = 0; q < 5; ++q) s[q] += w[size_t(k)] * hAt(q, y + k, x);
      const double mx = s[0], my = s[1];
      const double vx = s[2] - mx * mx, vy = s[3] - my * my, cxy = s[4] - mx * my;
      rowSum += ((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
    }
    rowSums[size_t(y)] = rowSum;
  });
  double total = 0.0;
  for (double r : rowSums) total += r;
  return total / (double(ow) * double(oh));
}

Image differenceImage(const Image& a, const Image& b, float scale) {
  requireSameSize(a, b);
  Image out(a.width, a.height);
  for (size_t i = 0; i < a.pixels.size(); ++i)
    out.pixels[i] =
        glm::vec4(glm::abs(glm::vec3(a.pixels[i]) - glm::vec3(b.pixels[i])) * scale, 1.0f);
  return out;
}

Image readPremultiplied(const std::filesystem::path& path) {
  if (imageFormatFor(path) == ImageFormat::Exr) return readExr(path);
  Image image = readPngCodes(path);
  for (glm::vec4& c : image.pixels) c = glm::vec4(glm::vec3(c) * c.a, c.a);
  return image;
}

PixelAgreement pixelAgreement(const Image& expected, const Image& actual, float tolerance) {
  PixelAgreement a;
  if (expected.pixels.size() != actual.pixels.size()) return a;
  a.pixels = expected.pixels.size();
  for (size_t p = 0; p < expected.pixels.size(); ++p) {
    const glm::vec4 d = glm::abs(expected.pixels[p] - actual.pixels[p]);
    const float m = std::max(std::max(d.r, d.g), std::max(d.b, d.a));
    a.maxDifference = std::max(a.maxDifference, m);
    a.within += m <= tolerance + kFloatSlack;
    a.identical += expected.pixels[p] == actual.pixels[p];
  }
  return a;
}

std::filesystem::path failureImageFolder() {
  const char* folder = std::getenv("DEEPIMAGE_TEST_IMAGES");
  return folder && *folder ? std::filesystem::path(folder) : std::filesystem::path();
}

std::vector<std::filesystem::path> writeComparisonImages(const std::filesystem::path& folder,
                                                         const std::string& name,
                                                         const Image& expected,
                                                         const Image& actual) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) throw FileError(folder.string(), "cannot create the folder: " + ec.message());
  std::vector<std::filesystem::path> written{folder / (name + ".expected.exr"),
                                             folder / (name + ".actual.exr")};
  writeImage(written[0].string(), expected);
  writeImage(written[1].string(), actual);
  if (expected.width == actual.width && expected.height == actual.height) {
    const float largest = pixelAgreement(expected, actual, 0.0f).maxDifference;
    written.push_back(folder / (name + ".diff.png"));
    writeImage(written.back().string(),
               differenceImage(expected, actual, largest > 0.0f ? 1.0f / largest : 1.0f));
  }
  return written;
}

}  // namespace deepimage::util
