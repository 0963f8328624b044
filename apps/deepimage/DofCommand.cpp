// deepimage dof: depth of field from a view's deep image. Captures every fragment on the CPU,
// sorts each pixel, turns the fragments into circles of confusion through the thin lens and
// composites them with HFR, Rays or Layers (thesis ch. 8; docs/DOF.md); or ray-traces the
// reference through the lens with the Embree peer. PNG is tone-clamped sRGB with straight alpha,
// EXR linear HDR and premultiplied, as everywhere else.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <optional>

#include "CommandSupport.h"
#include "Commands.h"
#include "DofCapture.h"
#include "Progress.h"
#include "Report.h"
#include "deepimage/Backend.h"
#include "deepimage/DofHdr.h"
#include "deepimage/DofHfr.h"
#include "deepimage/DofLayers.h"
#include "deepimage/DofRays.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/ThinLens.h"
#include "util/Timing.h"
#if DEEPIMAGE_HAVE_EMBREE
#include "deepimage/DofReference.h"
#endif

namespace deepimage::cli {
namespace {

struct DofOptions {
  std::string scene;
  std::string view;
  std::string method = "hfr";
  std::optional<float> fstop;
  std::optional<float> aperture;
  std::optional<float> focus;
  std::optional<float> sensor;
  std::string size;
  std::string output;
  int discs = 16;
  int rays = 16;
  int layers = 28;
  int spp = 64;  // the reference's lens samples a pixel
  std::string json;
  int threads = 0;
  bool quiet = false;
};

// The view's own setting, then the command line's numbers over it.
DofSetting lensSetting(const DofOptions& o, const View& view) {
  if (o.fstop && o.aperture) throw Error("--fstop and --aperture: give one, not both");
  if (!view.dof && (!o.focus || (!o.fstop && !o.aperture)))
    throw Error("view '" + view.name +
                "' names no depth of field: give --focus and --fstop (or --aperture)");
  DofSetting s = view.dof.value_or(DofSetting{});
  if (o.focus) s.focusDistance = *o.focus;
  if (o.fstop) s.fNumber = *o.fstop, s.apertureDiameter.reset();
  if (o.aperture) s.apertureDiameter = *o.aperture, s.fNumber.reset();
  if (o.sensor) s.sensorHeight = *o.sensor;
  if (const std::string problem = validateDofSetting(s); !problem.empty())
    throw Error("depth of field: " + problem);
  return s;
}

// Writes the image and the JSON report, prints what ran and the stages.
void finishDof(const DofOptions& o, const Scene& scene, const View& view, const ThinLens& lens,
               const FrameOptions& frameOptions, const Image& image, StageTable& stages,
               util::Clock::time_point total, Progress& progress, nlohmann::json& report,
               const std::string& note) {
  if (!o.output.empty()) {
    progress.stage("writing " + o.output);
    stages.timed("write", [&] {
      if (imageFormatFor(o.output) == ImageFormat::Exr) return writeImage(o.output, image);
      Image display = image;  // HDR tone-mapped for 8 bits; LDR as it is
      toneMapForDisplay(display);
      writeImage(o.output, display);
    });
  }
  stages.add("total", util::msSince(total));
  progress.done();
  const std::string method =
      o.method == "rays"     ? "Rays, " + std::to_string(o.rays) + " rays a pixel, 4 layers"
      : o.method == "layers" ? "Layers, " + std::to_string(o.layers) + " CoC intervals"
      : o.method == "hfr"    ? "HFR, " + std::to_string(o.discs) + " discs a cell"
                             : "reference, " + std::to_string(o.spp) + " lens samples a pixel";
  std::printf("scene %s, view %s, %dx%d, %d thread%s, %s\n", scene.name.c_str(), view.name.c_str(),
              frameOptions.width, frameOptions.height, threadCount(o.threads),
              threadCount(o.threads) == 1 ? "" : "s", method.c_str());
  std::printf("lens: aperture %g, focus %g, CoC radius %.1f px at infinity\n",
              double(lens.apertureDiameter()), double(lens.focusDistance()),
              double(lens.cocRadius(1e30f)));
  std::printf("%s\n", note.c_str());
  stages.print();
  if (!o.output.empty()) std::printf("wrote %s\n", o.output.c_str());
  if (!o.json.empty()) {
    nlohmann::json stageJson = nlohmann::json::object();
    for (const StageTime& row : stages.rows()) stageJson[row.stage] = row.ms;
    report["stages_ms"] = stageJson;
    writeTextFile(o.json, report.dump(2) + "\n");
    std::printf("wrote %s\n", o.json.c_str());
  }
}

int runDof(const DofOptions& o) {
  using util::Clock;
  const auto ms = util::msSince;
  // Everything checkable before any work: a typo costs nothing and writes nothing.
  if (o.method != "hfr" && o.method != "rays" && o.method != "layers" && o.method != "reference")
    throw Error("--method " + o.method + ": expected hfr, rays, layers or reference");
#if !DEEPIMAGE_HAVE_EMBREE
  if (o.method == "reference")
    throw Error(
        "--method reference needs the Embree peer: this build has none (DEEPIMAGE_EMBREE=OFF)");
#endif
  if (!o.output.empty()) imageFormatFor(o.output);
  checkOutputs({{"-o", o.output, ""}, {"--json", o.json, ".json"}}, {o.scene});
  std::optional<Size> size;
  if (!o.size.empty()) size = parseSize(o.size);
  for (const auto& [name, value] : {std::pair{"--fstop", o.fstop},
                                    {"--aperture", o.aperture},
                                    {"--focus", o.focus},
                                    {"--sensor", o.sensor}})
    if (value && !(std::isfinite(*value) && *value > 0.0f))
      throw Error(std::string(name) + ": expected a positive number");

  Progress progress(!o.quiet);
  StageTable stages;
  const auto total = Clock::now();
  auto t = Clock::now();
  progress.stage("loading " + o.scene);
  const Scene scene = loadScene(o.scene, DataPaths::fromEnvironment());
  const View& view = findView(scene, o.view);
  if (view.camera.projection != Projection::Perspective)
    throw Error("view '" + view.name +
                "' is orthographic: depth of field needs a perspective view");
  const DofSetting setting = lensSetting(o, view);
  stages.add("load scene", ms(t));

  // The deep image through the backend seam: the CPU backend's linearized LFB.
  FrameOptions frameOptions = dofFrameOptions(size ? size->width : scene.defaultWidth,
                                              size ? size->height : scene.defaultHeight, o.threads);
  frameOptions.progress = [&progress](double f) { progress.fraction(f); };
  const ThinLens lens(setting, view.camera.fovYDegrees, frameOptions.height);
  nlohmann::json report = {{"scene", scene.name},
                           {"view", view.name},
                           {"method", o.method},
                           {"width", frameOptions.width},
                           {"height", frameOptions.height},
                           {"threads", threadCount(o.threads)},
                           {"aperture", lens.apertureDiameter()},
                           {"focus", lens.focusDistance()}};
  Image image;
  if (o.method == "reference") {
#if DEEPIMAGE_HAVE_EMBREE
    progress.stage("building the BVH");
    t = Clock::now();
    const DofReferenceScene traced(scene, o.threads);
    stages.add("BVH build", ms(t));
    progress.stage("reference, " + std::to_string(o.spp) + " lens samples");
    DofReferenceOptions ro;
    ro.width = frameOptions.width;
    ro.height = frameOptions.height;
    ro.samples = o.spp;
    ro.threads = o.threads;
    ro.progress = frameOptions.progress;
    DofReferenceStats rs;
    image = renderDofReference(traced, view, lens, ro, &rs);
    stages.add("reference", rs.renderMs);
    nlohmann::json steps = nlohmann::json::array();
    for (const DofConvergenceStep& c : rs.convergence)
      steps.push_back({{"samples", c.samples},
                       {"rmse", c.rmse},
                       {"psnr", std::isfinite(c.psnr) ? nlohmann::json(c.psnr) : nullptr}});
    report["spp"] = o.spp;
    report["hits"] = rs.hits;
    report["convergence"] = steps;
    std::string note = "convergence, RMSE of the n/2-sample image against the n-sample one:";
    char step[48];
    for (const DofConvergenceStep& c : rs.convergence) {
      std::snprintf(step, sizeof step, " %d: %.5f", c.samples, c.rmse);
      note += step;
    }
    finishDof(o, scene, view, lens, frameOptions, image, stages, total, progress, report, note);
    return 0;
#endif
  }

  progress.stage("capturing the deep image");
  t = Clock::now();
  double sortMs = 0.0;
  const DofDeepImage captured = captureDofDeepImage(scene, view, frameOptions, &sortMs);
  stages.add(captured.hdr.empty() ? "capture" : "capture (colour and emission passes, sort)",
             ms(t) - sortMs);
  if (captured.hdr.empty()) stages.add("sort", sortMs);

  HfrStats hstats;
  RaysStats rstats;
  LayersStats lstats;
  std::string note;
  const std::clock_t cpuStart = std::clock();  // process CPU time: wall times mislead under load
  if (o.method == "rays") {
    progress.stage("depth of field (Rays)");
    RaysOptions rays;
    rays.rays = o.rays;
    rays.threads = o.threads;
    rays.hdr = captured.hdr;
    image = renderRays(captured.deep, lens, rays, &rstats);
    stages.add("Rays peel + N-buffers", rstats.buildMs);
    stages.add("Rays trace", rstats.traceMs);
    note = withCommas(rstats.steps) + " steps, " + withCommas(rstats.hits) + " hits, " +
           withCommas(rstats.truncated) + " rays cut at the step limit";
    report["rays"] = o.rays;
    report["steps"] = rstats.steps;
    report["hits"] = rstats.hits;
  } else if (o.method == "layers") {
    progress.stage("depth of field (Layers)");
    LayersOptions layers;
    layers.layers = o.layers;
    layers.threads = o.threads;
    layers.hdr = captured.hdr;
    image = renderLayers(captured.deep, lens, layers, &lstats);
    stages.add("Layers peel + mipmap", lstats.buildMs);
    stages.add("Layers blur + composite", lstats.blurMs);
    char line[96];
    std::snprintf(line, sizeof line, "%d layers held fragments, largest blur radius %.1f px",
                  lstats.layers, double(lstats.largestRadius));
    note = line;
    report["layers"] = o.layers;
    report["layers_used"] = lstats.layers;
  } else {
    progress.stage("depth of field (HFR)");
    HfrOptions hfr;
    hfr.discsPerCell = o.discs;
    hfr.threads = o.threads;
    hfr.hdr = captured.hdr;
    image = renderHfr(captured.deep, lens, hfr, &hstats);
    stages.add("HFR build", hstats.buildMs);
    stages.add("HFR composite", hstats.compositeMs);
    note = std::to_string(hstats.levels) + " levels, " + withCommas(hstats.discs) + " discs";
    report["discs"] = o.discs;
    report["levels"] = hstats.levels;
    report["disc_count"] = hstats.discs;
  }
  const double dofCpuMs = 1000.0 * double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  report["cpu_ms"] = dofCpuMs;
  char cpu[80];
  std::snprintf(cpu, sizeof cpu, "\ndepth of field: %.0f ms of CPU time (all threads)", dofCpuMs);
  note += cpu;
  // Over the scene's background, as a resolve puts it (linear, premultiplied).
  for (glm::vec4& p : image.pixels) p += (1.0f - p.a) * scene.background;
  finishDof(o, scene, view, lens, frameOptions, image, stages, total, progress, report, note);
  return 0;
}

}  // namespace

CommandRun addDofCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "dof",
      "Depth of field (thesis ch. 8): HFR, Rays or Layers from a view's deep image on the CPU, "
      "or the ray-traced reference");
  auto o = std::make_shared<DofOptions>();
  cmd->add_option("--scene", o->scene, "A built-in scene or a scene file")->required();
  cmd->add_option("--view", o->view, "A named view of the scene (default: its first view)");
  cmd->add_option("--method", o->method,
                  "hfr (default), rays, layers, or reference (ray-traced with Embree)");
  cmd->add_option("--fstop", o->fstop,
                  "f-number N: aperture = focal length / N (default: the view's setting)");
  cmd->add_option("--aperture", o->aperture,
                  "Aperture diameter in scene units (instead of --fstop)");
  cmd->add_option("--focus", o->focus, "Focus distance in scene units (default: the view's)");
  cmd->add_option(
      "--sensor", o->sensor,
      "Sensor height in scene units, for --fstop (default 0.024: 35 mm film in metres)");
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT (default: the scene's)");
  cmd->add_option("--discs", o->discs, "HFR discs a cell (default 16)")->check(CLI::Range(1, 255));
  cmd->add_option("--rays", o->rays, "Rays: lens samples a pixel (default 16)")
      ->check(CLI::Range(1, 4096));
  cmd->add_option("--layers", o->layers, "Layers: CoC intervals (default 28)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--spp", o->spp, "Reference: lens samples a pixel (default 64)")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--json", o->json,
                  "Also write what ran, the stages and (reference) the "
                  "convergence as JSON");
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("-o,--output", o->output, "Output image, .png or .exr (default: none)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  return [o] { return runDof(*o); };
}

}  // namespace deepimage::cli
