// `deepimage bench --table approx`: for each view, one capture into the linearized LFB (which
// keeps each pixel's fragments in arrival order), then the exact resolve (BMA-RBS-L, and RBS-G
// for the in-place cost of exactness) and every approximation on that same capture, each image
// measured against the exact one. The order-dependent methods are run a second time on a capture
// of the scene with its primitive order reversed (reversePrimitiveOrder), and the difference is
// reported. Written as Markdown, JSON and (with --out) a plot of error against time per view.
#include "BenchApproxTable.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "CommandSupport.h"
#include "PlotScript.h"
#include "Progress.h"
#include "Report.h"
#include "deepimage/ApproxOit.h"
#include "deepimage/Error.h"
#include "deepimage/Lfb.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/Technique.h"
#include "util/Flip.h"
#include "util/ImageCompare.h"

namespace deepimage::cli {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Median wall time of f over the timed runs, after the warm-up runs.
template <class F>
double timedMedian(const ApproxTableRequest& r, F&& f) {
  std::vector<double> ms;
  for (int i = 0; i < r.warmup + r.repeat; ++i) {
    const auto start = Clock::now();
    f();
    const double t = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (i >= r.warmup) ms.push_back(t);
  }
  return median(ms);
}

// Every metric of one image against another; FLIP on the colour a viewer sees over black.
struct Measured {
  util::ImageDifference d;
  double flip = 0.0;
};
Measured measure(const Image& image, const Image& against) {
  return {util::compareImages(image, against), util::meanFlip(image, against)};
}

nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nullptr;
}

nlohmann::json errorJson(const Measured& e) {
  return {{"fuzz", e.d.fuzz},
          {"rmse", e.d.rmse},
          {"psnr", finiteOrNull(e.d.psnr)},
          {"ssim", finiteOrNull(e.d.ssim)},
          {"share_over", e.d.shareOver},
          {"max", e.d.maxDifference},
          {"flip", e.flip}};
}

struct Row {
  ApproxTechnique technique;
  double resolveMs = 0.0;
  Measured error;                    // against the exact image
  std::optional<Measured> reversed;  // the reversed capture's image against the exact image
  std::optional<Measured> change;    // the reversed capture's image against the forward one
};

struct ViewResult {
  std::string scene, view;
  DepthComplexity dc;
  double captureMs = 0.0, reversedCaptureMs = 0.0;
  double lfbBytesPerPixel = 0.0;
  double exactMs = 0.0, rbsgMs = 0.0;
  bool rbsgExact = true;
  bool reversedExactSame = true;  // the exact resolve of the reversed capture is the same image
  std::vector<Row> rows;
};

ViewResult measureView(const ApproxTableRequest& r, const Scene& scene, const std::string& name,
                       const View& view, const std::vector<ApproxTechnique>& techniques,
                       Progress& progress) {
  ViewResult v{name, view.name};
  RasterOptions raster;
  raster.width = r.width;
  raster.height = r.height;
  raster.threads = r.threads;
  const std::string label = name + " " + view.name;
  progress.stage("capturing " + label);
  const auto lfb = makeLfb(LfbLayout::Linearized);
  std::vector<double> captures;
  LfbStats stats;
  for (int i = 0; i < r.warmup + r.repeat; ++i) {
    stats = captureLfb(*lfb, scene, view, raster);
    if (i >= r.warmup) captures.push_back(stats.totalMs());
  }
  v.captureMs = median(captures);
  const DeepImage arrival = lfb->toDeepImage();  // before RBS-G sorts the lists in place
  v.dc = arrival.depthComplexity();
  v.lfbBytesPerPixel = double(stats.memoryBytes()) / double(arrival.pixelCount());

  ResolveOptions exact;
  exact.technique = parseTechnique("BMA-RBS-L");
  exact.threads = r.threads;
  Image exactImage;
  progress.stage("exact resolve of " + label);
  v.exactMs = timedMedian(r, [&] { exactImage = resolveLfb(*lfb, scene.background, exact); });

  progress.stage("reversed capture of " + label);
  const DeepImage reversed = [&] {  // its LFB goes once its lists are out
    const auto reversedLfb = makeLfb(LfbLayout::Linearized);
    v.reversedCaptureMs =
        captureLfb(*reversedLfb, reversePrimitiveOrder(scene), view, raster).totalMs();
    v.reversedExactSame =
        resolveLfb(*reversedLfb, scene.background, exact).pixels == exactImage.pixels;
    return reversedLfb->toDeepImage();
  }();

  for (ApproxTechnique t : techniques) {
    t.nearPlane = view.camera.nearPlane;
    t.farPlane = view.camera.farPlane;
    progress.stage(t.name() + " on " + label);
    Row row{t};
    Image image;
    row.resolveMs = timedMedian(r, [&] { image = resolveApprox(arrival, scene.background, t); });
    row.error = measure(image, exactImage);
    // The order-independent methods change by float rounding only (tests/ApproxOitOrderTest):
    // their reversed columns are left out, which halves the cost of the slowest resolves.
    if (t.orderDependent()) {
      const Image back = resolveApprox(reversed, scene.background, t);
      row.reversed = measure(back, exactImage);
      row.change = measure(back, image);
    }
    v.rows.push_back(row);
  }

  // The cost of exactness sorted in LFB memory: RBS-G sorts the lists in place, so every run
  // after the first resolves a fresh capture.
  ResolveOptions rbsg = exact;
  rbsg.technique = parseTechnique("RBS-G");
  progress.stage("RBS-G on " + label);
  std::vector<double> ms;
  for (int i = 0; i < r.warmup + r.repeat; ++i) {
    if (i > 0) captureLfb(*lfb, scene, view, raster);
    const auto start = Clock::now();
    const Image image = resolveLfb(*lfb, scene.background, rbsg);
    const double t = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (i >= r.warmup) ms.push_back(t);
    v.rbsgExact = v.rbsgExact && image.pixels == exactImage.pixels;
  }
  v.rbsgMs = median(ms);
  return v;
}

std::string fixed(double v, int digits) {
  if (std::isinf(v)) return "inf";
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string markdown(const std::vector<ViewResult>& views) {
  std::ostringstream md;
  for (const ViewResult& v : views) {
    md << "### " << v.scene << " " << v.view << ": " << v.dc.totalFragments
       << " fragments, peak depth " << v.dc.peak << ", mean " << fixed(v.dc.meanOverCovered, 1)
       << " over covered pixels\n\n"
       << "Capture (linearized LFB, shared by every row) " << fixed(v.captureMs, 1)
       << " ms; exact resolve BMA-RBS-L " << fixed(v.exactMs, 1) << " ms, RBS-G "
       << fixed(v.rbsgMs, 1) << " ms" << (v.rbsgExact ? "" : " (NOT EXACT)") << "; LFB "
       << fixed(v.lfbBytesPerPixel, 1) << " B/pixel. Reversed primitive order: capture "
       << fixed(v.reversedCaptureMs, 1) << " ms, exact image "
       << (v.reversedExactSame ? "unchanged" : "CHANGED") << ".\n\n"
       << "| technique | passes | B/pixel | order-dep. | resolve ms | RMSE | PSNR dB | SSIM | "
          "over 2/255 | FLIP | reversed: PSNR dB | FLIP | reversed vs forward: PSNR dB |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const Row& row : v.rows) {
      const ApproxTechnique& t = row.technique;
      md << "| " << t.name() << " | " << t.geometryPasses() << " | " << t.memoryPerPixel() << " | "
         << (t.orderDependent() ? "yes" : "no") << " | " << fixed(row.resolveMs, 1) << " | "
         << fixed(row.error.d.rmse, 5) << " | " << fixed(row.error.d.psnr, 1) << " | "
         << fixed(row.error.d.ssim, 4) << " | " << fixed(100.0 * row.error.d.shareOver, 2) << "% | "
         << fixed(row.error.flip, 4) << " | ";
      if (row.reversed)
        md << fixed(row.reversed->d.psnr, 1) << " | " << fixed(row.reversed->flip, 4) << " | "
           << fixed(row.change->d.psnr, 1) << " |\n";
      else
        md << "- | - | - |\n";
    }
    md << "\n";
  }
  // One line per technique across the views: PSNR against the exact image.
  if (!views.empty()) {
    md << "### PSNR (dB) against the exact image, every view\n\n| technique |";
    for (const ViewResult& v : views) md << " " << v.scene << " " << v.view << " |";
    md << "\n|---|";
    for (size_t i = 0; i < views.size(); ++i) md << "---|";
    md << "\n";
    for (size_t t = 0; t < views.front().rows.size(); ++t) {
      md << "| " << views.front().rows[t].technique.name() << " |";
      for (const ViewResult& v : views) md << " " << fixed(v.rows[t].error.d.psnr, 1) << " |";
      md << "\n";
    }
    md << "\n";
  }
  return md.str();
}

nlohmann::json json(const ApproxTableRequest& r, const std::vector<ViewResult>& views) {
  nlohmann::json j;
  j["table"] = "approx";
  j["width"] = r.width;
  j["height"] = r.height;
  j["threads"] = threadCount(r.threads);
  j["warmup"] = r.warmup;
  j["repeat"] = r.repeat;
  j["exact"] = "BMA-RBS-L on the same capture";
  j["metrics"] =
      "premultiplied RGB in [0, 1] (deepimage compare); SSIM 11x11 Gaussian per channel; "
      "FLIP: LDR-FLIP mean over pixels, 67 pixels per degree";
  nlohmann::json list = nlohmann::json::array();
  for (const ViewResult& v : views) {
    nlohmann::json jv;
    jv["scene"] = v.scene;
    jv["view"] = v.view;
    jv["fragments"] = v.dc.totalFragments;
    jv["peak"] = v.dc.peak;
    jv["mean_over_covered"] = v.dc.meanOverCovered;
    jv["capture_ms"] = v.captureMs;
    jv["reversed_capture_ms"] = v.reversedCaptureMs;
    jv["lfb_bytes_per_pixel"] = v.lfbBytesPerPixel;
    jv["exact_resolve_ms"] = v.exactMs;
    jv["rbsg_resolve_ms"] = v.rbsgMs;
    jv["rbsg_exact"] = v.rbsgExact;
    jv["reversed_exact_same"] = v.reversedExactSame;
    nlohmann::json rows = nlohmann::json::array();
    for (const Row& row : v.rows) {
      const ApproxTechnique& t = row.technique;
      rows.push_back(
          {{"technique", t.name()},
           {"passes", t.geometryPasses()},
           {"bytes_per_pixel", t.memoryPerPixel()},
           {"order_dependent", t.orderDependent()},
           {"resolve_ms", row.resolveMs},
           {"error", errorJson(row.error)},
           {"reversed_error", row.reversed ? errorJson(*row.reversed) : nlohmann::json(nullptr)},
           {"reversed_vs_forward", row.change ? errorJson(*row.change) : nlohmann::json(nullptr)}});
    }
    jv["rows"] = rows;
    list.push_back(jv);
  }
  j["approx_views"] = list;
  return j;
}

}  // namespace

int runApproxTable(const ApproxTableRequest& r) {
  std::vector<ApproxTechnique> techniques;
  for (const std::string& t : r.techniques) techniques.push_back(parseApproxTechnique(t));
  if (techniques.empty()) techniques = allApproxTechniques();
  const std::filesystem::path out = r.out;
  const std::string jsonPath = r.out.empty() ? r.json : (out / "approx.json").string();
  const std::string mdPath = r.out.empty() ? r.markdown : (out / "approx.md").string();
  if (!r.out.empty()) {
    if (!r.json.empty() || !r.markdown.empty())
      throw Error("--out writes approx.json and approx.md: leave out --json, --markdown");
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec || !std::filesystem::is_directory(out))
      throw FileError(r.out, "cannot create the report folder");
  }
  checkOutputs({{"--json", jsonPath, ".json"}, {"--markdown", mdPath, ".md"}});
  // TBB's parallel loops (the approximations, the metrics) on the same thread count as the rest.
  const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                    size_t(threadCount(r.threads)));

  Progress progress(!r.quiet);
  const DataPaths data = DataPaths::fromEnvironment();
  std::vector<ViewResult> views;
  for (const auto& [scenePath, viewName] : r.views) {
    progress.stage("loading " + scenePath);
    Scene scene = loadScene(scenePath, data);
    if (r.overrides) r.overrides->apply(scene);
    const std::string name =
        isLibraryScene(scenePath) ? scenePath : std::filesystem::path(scenePath).stem().string();
    views.push_back(measureView(r, scene, name, findView(scene, viewName), techniques, progress));
  }
  progress.done();

  const std::string md = markdown(views);
  std::printf("deepimage bench --table approx: %dx%d, %d threads, %d warm-up + %d timed runs\n\n%s",
              r.width, r.height, threadCount(r.threads), r.warmup, r.repeat, md.c_str());
  if (!mdPath.empty()) writeTextFile(mdPath, md);
  if (!jsonPath.empty()) {
    writeTextFile(jsonPath, json(r, views).dump(2) + "\n");
    std::printf("\nwrote %s\n", jsonPath.c_str());
  }
  if (!r.out.empty()) {
    std::printf("wrote %s\n", mdPath.c_str());
    plotBenchReport(jsonPath, out);
  }
  for (const ViewResult& v : views)
    if (!v.rbsgExact || !v.reversedExactSame) {
      std::fprintf(stderr, "deepimage: error: the exact resolve on %s %s is not stable (%s)\n",
                   v.scene.c_str(), v.view.c_str(),
                   v.rbsgExact ? "the reversed capture resolves to another image"
                               : "RBS-G disagrees with BMA-RBS-L");
      return 1;
    }
  return 0;
}

}  // namespace deepimage::cli
