// Approximate OIT measured against the exact answer (issue 21): for each view, one capture into
// the linearized LFB (which keeps each pixel's fragments in arrival order), then every
// approximation and the exact resolve (BMA-RBS-L) on that same capture. Prints per method the
// resolve time (median of 3), memory per pixel, and the error against the exact image; for the
// order-dependent methods also the error with the scene's primitive order reversed, which is
// each pixel's list reversed (pixels receive fragments in primitive order, one per triangle).
//   deepimage_approx_bench [WIDTHxHEIGHT] [scene:view ...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "deepimage/ApproxOit.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/Lfb.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/Technique.h"
#include "util/ImageCompare.h"

namespace {

using namespace deepimage;
using Clock = std::chrono::steady_clock;

template <class F>
double medianMs(F&& f, int runs = 3) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    const auto start = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

DeepImage reversedLists(const DeepImage& d) {
  std::vector<Fragment> fragments = d.fragments();
  for (size_t p = 0; p < d.pixelCount(); ++p)
    std::reverse(fragments.begin() + long(d.offsets()[p]),
                 fragments.begin() + long(d.offsets()[p + 1]));
  return DeepImage(d.width(), d.height(), d.offsets(), std::move(fragments));
}

void errorCells(const Image& a, const Image& exact) {
  const util::ImageDifference e = util::compareImages(a, exact);
  std::printf(" %.5f | %.5f | %.1f | %.4f | %.2f%% |", e.fuzz, e.rmse, e.psnr, e.ssim,
              100.0 * e.shareOver);
}

void benchView(const std::string& sceneName, const std::string& viewName, int width, int height) {
  const Scene scene = makeLibraryScene(sceneName, DataPaths::fromEnvironment());
  const View* view = viewName.empty() ? &scene.views.front() : scene.findView(viewName);
  if (!view) throw Error("scene " + sceneName + " has no view " + viewName);
  RasterOptions raster;
  raster.width = width;
  raster.height = height;
  const auto lfb = makeLfb(LfbLayout::Linearized);
  const LfbStats capture = captureLfb(*lfb, scene, *view, raster);
  const DeepImage arrival = lfb->toDeepImage();
  const DeepImage reversed = reversedLists(arrival);
  const DepthComplexity dc = arrival.depthComplexity();

  ResolveOptions exactOptions;
  exactOptions.technique = parseTechnique("BMA-RBS-L");
  Image exact;
  const double exactMs =
      medianMs([&] { exact = resolveLfb(*lfb, scene.background, exactOptions); });
  std::printf(
      "\n### %s %s, %dx%d: %llu fragments, peak depth %u, mean %.1f over covered; "
      "capture %.1f ms\n\n",
      sceneName.c_str(), view->name.c_str(), width, height, (unsigned long long)dc.totalFragments,
      dc.peak, dc.meanOverCovered, capture.totalMs());
  std::printf(
      "| method | passes | bytes/pixel | resolve ms | fuzz | RMSE | PSNR dB | SSIM | "
      "over 2/255 | reversed: fuzz | RMSE | PSNR dB | SSIM | over 2/255 |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::printf(
      "| exact BMA-RBS-L | 2 (count, pack) | %.1f (LFB) | %.1f | 0 | 0 | inf | 1 | 0%% | | | | | "
      "|\n",
      double(capture.memoryBytes()) / double(arrival.pixelCount()), exactMs);
  for (ApproxTechnique t : allApproxTechniques()) {
    t.nearPlane = view->camera.nearPlane;
    t.farPlane = view->camera.farPlane;
    Image image;
    const double ms = medianMs([&] { image = resolveApprox(arrival, scene.background, t); });
    std::printf("| %s | %u | %u | %.1f |", t.name().c_str(), t.geometryPasses(), t.memoryPerPixel(),
                ms);
    errorCells(image, exact);
    if (t.orderDependent())
      errorCells(resolveApprox(reversed, scene.background, t), exact);
    else
      std::printf(" | | | | |");
    std::printf("\n");
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    int width = 640, height = 360;
    std::vector<std::string> views;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (std::sscanf(a.c_str(), "%dx%d", &width, &height) == 2) continue;
      views.push_back(a);
    }
    if (views.empty())
      views = {"powerplant:v1", "atrium:v1", "hairball:fwd", "smoke:default", "tori:default"};
    for (const std::string& v : views) {
      const size_t colon = v.find(':');
      benchView(v.substr(0, colon), colon == std::string::npos ? "" : v.substr(colon + 1), width,
                height);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deepimage_approx_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
