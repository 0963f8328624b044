// deepimage compare: how far apart two flat images are, in the metrics the thesis and its peers
// report (ImageMagick's fuzz, RMSE, PSNR, SSIM, the share of pixels over a threshold) and
// NVIDIA's LDR-FLIP (util/Flip.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "Commands.h"
#include "Report.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Srgb.h"
#include "util/Flip.h"
#include "util/ImageCompare.h"

namespace deepimage::cli {
namespace {

struct CompareCliOptions {
  std::string a;
  std::string b;
  std::string diff;
  float diffScale = 1.0f;
  std::string json;
  std::string metric;
  double threshold = 2.0 / 255.0;
};

// FLIP reads linear RGB: a PNG's values are sRGB codes (times alpha), decoded here; an EXR's are
// linear already. Either is clamped to [0, 1] inside FLIP.
Image linearForFlip(const Image& image, const std::string& path) {
  if (std::filesystem::path(path).extension() != ".png") return image;
  Image linear = image;
  for (glm::vec4& p : linear.pixels)  // the straight code is the stored value over alpha
    for (int c = 0; c < 3; ++c)
      p[c] = p.a > 0.0f
                 ? float(srgbToLinear(std::clamp(double(p[c]) / double(p.a), 0.0, 1.0))) * p.a
                 : 0.0f;
  return linear;
}

// JSON has no infinity or NaN: equal images (PSNR) and tiny ones (SSIM) write null.
nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nullptr;
}

int runCompare(const CompareCliOptions& o) {
  const bool flipOnly = o.metric == "flip";
  if (!o.metric.empty() && !flipOnly) util::metricValue({}, o.metric);  // unknown names fail first
  if (!o.diff.empty()) imageFormatFor(o.diff);
  if (!(o.threshold >= 0.0 && o.threshold <= 1.0))
    throw Error("--threshold: expected a number in [0, 1], got " + std::to_string(o.threshold));
  const Image a = util::readPremultiplied(o.a);
  const Image b = util::readPremultiplied(o.b);
  if (a.width != b.width || a.height != b.height)
    throw Error(o.a + " (" + std::to_string(a.width) + "x" + std::to_string(a.height) + ") and " +
                o.b + " (" + std::to_string(b.width) + "x" + std::to_string(b.height) +
                ") differ in size");
  util::CompareOptions options;
  options.threshold = o.threshold;
  const util::ImageDifference d = util::compareImages(a, b, options);
  // FLIP names A the reference; both of its pipelines are symmetric, so the order does not matter.
  const double flip = util::meanFlip(linearForFlip(a, o.a), linearForFlip(b, o.b));

  if (!o.diff.empty()) writeImage(o.diff, util::differenceImage(a, b, o.diffScale));
  if (!o.json.empty()) {
    nlohmann::json j;
    j["a"] = o.a;
    j["b"] = o.b;
    j["width"] = d.width;
    j["height"] = d.height;
    j["fuzz"] = d.fuzz;
    j["rmse"] = d.rmse;
    j["mse"] = d.mse;
    j["psnr"] = finiteOrNull(d.psnr);
    j["ssim"] = finiteOrNull(d.ssim);
    j["ssim_definition"] =
        "Wang et al. 2004, 11x11 Gaussian sigma 1.5, K1 0.01, K2 0.03, "
        "per channel R, G, B (premultiplied) then averaged, valid windows";
    j["flip"] = flip;
    j["flip_definition"] =
        "LDR-FLIP (Andersson et al. 2020), mean over pixels, 67 pixels per degree";
    j["max"] = d.maxDifference;
    j["threshold"] = o.threshold;
    j["pixels_over"] = d.pixelsOver;
    j["share_over"] = d.shareOver;
    writeTextFile(o.json, j.dump(2) + "\n");
  }
  if (!o.metric.empty()) {
    std::printf("%.9g\n", flipOnly ? flip : util::metricValue(d, o.metric));
    return 0;
  }
  std::printf("%s vs %s (%dx%d, premultiplied RGB)\n", o.a.c_str(), o.b.c_str(), d.width, d.height);
  std::printf("fuzz        %.6f  (ImageMagick 6 compare -metric fuzz)\n", d.fuzz);
  std::printf("rmse        %.6f\n", d.rmse);
  std::printf("psnr        %.3f dB\n", d.psnr);
  if (std::isfinite(d.ssim))
    std::printf("ssim        %.6f  (11x11 Gaussian, mean of R, G, B)\n", d.ssim);
  else
    std::printf("ssim        n/a   (a side is under the 11-pixel window)\n");
  std::printf("flip        %.6f  (LDR-FLIP, mean over pixels)\n", flip);
  std::printf("max         %.6f\n", d.maxDifference);
  std::printf("over %.4f %.3f%% (%llu of %llu pixels)\n", o.threshold, 100.0 * d.shareOver,
              static_cast<unsigned long long>(d.pixelsOver),
              static_cast<unsigned long long>(size_t(d.width) * size_t(d.height)));
  if (!o.diff.empty()) std::printf("wrote %s\n", o.diff.c_str());
  if (!o.json.empty()) std::printf("wrote %s\n", o.json.c_str());
  return 0;
}

}  // namespace

CommandRun addCompareCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("compare", "Compare two flat images (PNG or EXR)");
  auto o = std::make_shared<CompareCliOptions>();
  cmd->add_option("a", o->a, "The first image (.png or .exr)")->required();
  cmd->add_option("b", o->b, "The second image, the same size")->required();
  cmd->add_option("--diff", o->diff, "Write |A - B| per colour channel (.png or .exr)");
  cmd->add_option("--diff-scale", o->diffScale, "Multiply the difference image (default 1)");
  cmd->add_option("--json", o->json, "Write every metric as JSON");
  cmd->add_option("--metric", o->metric,
                  "Print one metric only: fuzz, rmse, mse, psnr, ssim, flip, max, share-over");
  cmd->add_option("--threshold", o->threshold,
                  "A channel difference above this counts a pixel as over (default 2/255)");
  return [o] { return runCompare(*o); };
}

}  // namespace deepimage::cli
