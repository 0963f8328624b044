// bench --table dof (BenchDofTable.h). Per view: capture and sort once, trace the reference once
// (the truth; its own time and convergence), then each method of dofMethods() after a warm-up,
// timed, its median image compared with the reference.
#include "BenchDofTable.h"

#include <time.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "CommandSupport.h"
#include "DofCapture.h"
#include "Progress.h"
#include "Report.h"
#include "deepimage/DofHfr.h"
#include "deepimage/DofLayers.h"
#include "deepimage/DofRays.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/ThinLens.h"
#include "util/ImageCompare.h"
#include "util/Statistics.h"
#include "util/Timing.h"
#if DEEPIMAGE_HAVE_EMBREE
#include "deepimage/DofReference.h"
#endif

namespace deepimage::cli {
#if DEEPIMAGE_HAVE_EMBREE
namespace {

// What every method reads: one view's sorted deep image and its lens.
struct DofInput {
  const Scene& scene;
  const DofDeepImage& captured;
  const ThinLens& lens;
  int threads;
};

struct DofMethod {
  const char* name;
  // Linear premultiplied RGBA over the scene's background, as the reference gives it.
  std::function<Image(const DofInput&)> run;
};

void overBackground(Image& image, glm::vec4 background) {
  for (glm::vec4& p : image.pixels) p += (1.0f - p.a) * background;
}

// The methods measured against the reference, in the table's order.
const std::vector<DofMethod>& dofMethods() {
  static const std::vector<DofMethod> methods = {
      {"hfr",
       [](const DofInput& in) {
         HfrOptions o;
         o.threads = in.threads;
         o.hdr = in.captured.hdr;
         Image image = renderHfr(in.captured.deep, in.lens, o);
         overBackground(image, in.scene.background);
         return image;
       }},
      {"rays",
       [](const DofInput& in) {
         RaysOptions o;
         o.threads = in.threads;
         o.hdr = in.captured.hdr;
         Image image = renderRays(in.captured.deep, in.lens, o);
         overBackground(image, in.scene.background);
         return image;
       }},
      {"layers",
       [](const DofInput& in) {
         LayersOptions o;
         o.threads = in.threads;
         o.hdr = in.captured.hdr;
         Image image = renderLayers(in.captured.deep, in.lens, o);
         overBackground(image, in.scene.background);
         return image;
       }},
  };
  return methods;
}

// The metrics read colour in [0, 1]: HDR clamped, as a display shows it.
Image displayed(Image image) {
  for (glm::vec4& p : image.pixels) p = glm::clamp(p, glm::vec4(0.0f), glm::vec4(1.0f));
  return image;
}

double cpuMs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

struct DofRow {
  std::string scene, view, method;
  double ms = 0.0, cpuMs = 0.0;  // medians
  std::vector<double> runsMs;
  double psnr = 0.0, ssim = 0.0, rmse = 0.0;
};

nlohmann::json finiteOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace
#endif

int runDofBench(const DofBenchOptions& o) {
#if !DEEPIMAGE_HAVE_EMBREE
  (void)o;
  throw Error(
      "--table dof measures against the ray-traced reference, which needs the Embree "
      "peer: this build has none (DEEPIMAGE_EMBREE=OFF)");
#else
  if (o.spp < 1) throw Error("--spp must be >= 1");
  checkOutputs({{"--json", o.json, ".json"}, {"--markdown", o.markdown, ".md"}});
  Progress progress(!o.quiet);
  const DataPaths data = DataPaths::fromEnvironment();
  std::vector<DofRow> rows;
  nlohmann::json views = nlohmann::json::array();
  for (const auto& [scenePath, viewName] : o.views) {
    progress.stage("loading " + scenePath);
    const Scene scene = loadScene(scenePath, data);
    const std::string sceneName =
        isLibraryScene(scenePath) ? scenePath : std::filesystem::path(scenePath).stem().string();
    const View& view = findView(scene, viewName);
    if (!view.dof || view.camera.projection != Projection::Perspective)
      throw Error("bench --table dof: view '" + view.name + "' of " + sceneName +
                  " names no depth of field (a perspective view with a \"dof\" setting)");
    const ThinLens lens(*view.dof, view.camera.fovYDegrees, o.height);
    const std::string label = sceneName + " " + view.name;

    progress.stage("capturing " + label);
    FrameOptions frame = dofFrameOptions(o.width, o.height, o.threads);
    double sortMs = 0.0;
    DofDeepImage captured;
    const double captureMs =
        util::timeMs([&] { captured = captureDofDeepImage(scene, view, frame, &sortMs); });

    progress.stage("reference for " + label + ", " + std::to_string(o.spp) + " lens samples");
    const DofReferenceScene traced(scene, o.threads);
    DofReferenceOptions ro;
    ro.width = o.width;
    ro.height = o.height;
    ro.samples = o.spp;
    ro.threads = o.threads;
    ro.progress = [&progress](double f) { progress.fraction(f); };
    DofReferenceStats rs;
    const double referenceCpu0 = cpuMs();
    const Image reference = renderDofReference(traced, view, lens, ro, &rs);
    const double referenceCpu = cpuMs() - referenceCpu0;
    nlohmann::json convergence = nlohmann::json::array();
    for (const DofConvergenceStep& c : rs.convergence)
      convergence.push_back(
          {{"samples", c.samples}, {"rmse", c.rmse}, {"psnr", finiteOrNull(c.psnr)}});
    rows.push_back({sceneName,
                    view.name,
                    "reference",
                    rs.renderMs,
                    referenceCpu,
                    {rs.renderMs},
                    INFINITY,
                    1.0,
                    0.0});
    views.push_back({{"scene", sceneName},
                     {"view", view.name},
                     {"aperture", lens.apertureDiameter()},
                     {"focus", lens.focusDistance()},
                     {"coc_radius_at_infinity_px", lens.cocRadius(1e30f)},
                     {"fragments", captured.deep.fragmentCount()},
                     {"hdr", !captured.hdr.empty()},
                     {"capture_ms", captureMs - sortMs},
                     {"sort_ms", sortMs},
                     {"reference_bvh_ms", rs.buildMs},
                     {"reference_spp", rs.samples},
                     {"reference_convergence", convergence}});

    const DofInput input{scene, captured, lens, o.threads};
    for (const DofMethod& method : dofMethods()) {
      progress.stage(std::string(method.name) + " on " + label);
      DofRow row{sceneName, view.name, method.name};
      Image image;
      for (int i = 0; i < o.repeats.warmup; ++i) image = method.run(input);
      std::vector<double> cpu;
      for (int i = 0; i < o.repeats.repeat; ++i) {
        const double c0 = cpuMs();
        row.runsMs.push_back(util::timeMs([&] { image = method.run(input); }));
        cpu.push_back(cpuMs() - c0);
      }
      row.ms = util::median(row.runsMs);
      row.cpuMs = util::median(cpu);
      const util::ImageDifference d = util::compareImages(displayed(reference), displayed(image));
      row.psnr = d.psnr, row.ssim = d.ssim, row.rmse = d.rmse;
      rows.push_back(std::move(row));
    }
  }
  progress.done();

  std::ostringstream md;
  md << "| scene | view | method | ms (median) | CPU ms | PSNR dB | SSIM |\n"
     << "|---|---|---|---:|---:|---:|---:|\n";
  for (const DofRow& r : rows)
    md << "| " << r.scene << " | " << r.view << " | " << r.method << " | " << fixed(r.ms, 1)
       << " | " << fixed(r.cpuMs, 1) << " | "
       << (r.method == "reference" ? "(truth)" : fixed(r.psnr, 2)) << " | "
       << (r.method == "reference" ? "" : fixed(r.ssim, 4)) << " |\n";
  md << "\nReference convergence (RMSE of the n/2-sample image against the n-sample one):\n\n";
  for (const nlohmann::json& v : views) {
    md << "- " << v["scene"].get<std::string>() << " " << v["view"].get<std::string>() << ":";
    for (const nlohmann::json& c : v["reference_convergence"])
      md << " " << c["samples"].get<int>() << ": " << fixed(c["rmse"].get<double>(), 5);
    md << "\n";
  }
  std::printf(
      "deepimage bench --table dof: %dx%d, %d threads, %d warm-up + %d timed runs a method, "
      "reference %d lens samples (traced once)\n\n%s",
      o.width, o.height, threadCount(o.threads), o.repeats.warmup, o.repeats.repeat, o.spp,
      md.str().c_str());
  if (!o.markdown.empty()) writeTextFile(o.markdown, md.str());
  if (!o.json.empty()) {
    nlohmann::json rowsJson = nlohmann::json::array();
    for (const DofRow& r : rows)
      rowsJson.push_back({{"scene", r.scene},
                          {"view", r.view},
                          {"method", r.method},
                          {"ms", r.ms},
                          {"cpu_ms", r.cpuMs},
                          {"runs_ms", r.runsMs},
                          {"psnr", finiteOrNull(r.psnr)},
                          {"ssim", finiteOrNull(r.ssim)},
                          {"rmse", r.rmse}});
    const nlohmann::json j = {{"table", "dof"},
                              {"width", o.width},
                              {"height", o.height},
                              {"threads", threadCount(o.threads)},
                              {"warmup", o.repeats.warmup},
                              {"repeat", o.repeats.repeat},
                              {"spp", o.spp},
                              {"views", views},
                              {"rows", rowsJson}};
    writeTextFile(o.json, j.dump(2) + "\n");
    std::printf("\nwrote %s\n", o.json.c_str());
  }
  return 0;
#endif
}

}  // namespace deepimage::cli
