// deepimage dof: depth of field from a view's deep image. Captures every fragment on the CPU,
// sorts each pixel, turns the fragments into circles of confusion through the thin lens and
// composites them with HFR, Rays or Layers (thesis ch. 8; docs/DOF.md). PNG is tone-clamped
// sRGB with straight alpha, EXR linear HDR and premultiplied, as everywhere else.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <optional>

#include "CommandSupport.h"
#include "Commands.h"
#include "Progress.h"
#include "Report.h"
#include "deepimage/Backend.h"
#include "deepimage/DofHfr.h"
#include "deepimage/DofLayers.h"
#include "deepimage/DofRays.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/ThinLens.h"
#include "util/Timing.h"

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

int runDof(const DofOptions& o) {
  using util::Clock;
  const auto ms = util::msSince;
  // Everything checkable before any work: a typo costs nothing and writes nothing.
  if (o.method != "hfr" && o.method != "rays" && o.method != "layers")
    throw Error("--method " + o.method + ": not built yet (this version has hfr, rays, layers)");
  if (!o.output.empty()) imageFormatFor(o.output);
  checkOutputs({{"-o", o.output, ""}}, {o.scene});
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
  FrameOptions frameOptions;
  frameOptions.width = size ? size->width : scene.defaultWidth;
  frameOptions.height = size ? size->height : scene.defaultHeight;
  frameOptions.threads = o.threads;
  frameOptions.layout = LfbLayout::Linearized;
  frameOptions.readCounts = false;
  frameOptions.progress = [&progress](double f) { progress.fraction(f); };
  const ThinLens lens(setting, view.camera.fovYDegrees, frameOptions.height);

  progress.stage("capturing the deep image");
  t = Clock::now();
  const std::unique_ptr<Backend> backend = makeBackend(BackendKind::Cpu);
  backend->check(frameOptions);
  Frame frame;
  backend->capture(scene, view, frameOptions, frame);
  DeepImage deep = backend->readDeepImage(frameOptions);
  stages.add("capture", ms(t));
  stages.timed("sort", [&] { deep.sortPixels(); });

  HfrStats hstats;
  RaysStats rstats;
  LayersStats lstats;
  Image image;
  const std::clock_t cpuStart = std::clock();  // process CPU time: wall times mislead under load
  if (o.method == "rays") {
    progress.stage("depth of field (Rays)");
    RaysOptions rays;
    rays.rays = o.rays;
    rays.threads = o.threads;
    image = renderRays(deep, lens, rays, &rstats);
    stages.add("Rays peel + N-buffers", rstats.buildMs);
    stages.add("Rays trace", rstats.traceMs);
  } else if (o.method == "layers") {
    progress.stage("depth of field (Layers)");
    LayersOptions layers;
    layers.layers = o.layers;
    layers.threads = o.threads;
    image = renderLayers(deep, lens, layers, &lstats);
    stages.add("Layers peel + mipmap", lstats.buildMs);
    stages.add("Layers blur + composite", lstats.blurMs);
  } else {
    progress.stage("depth of field (HFR)");
    HfrOptions hfr;
    hfr.discsPerCell = o.discs;
    hfr.threads = o.threads;
    image = renderHfr(deep, lens, hfr, &hstats);
    stages.add("HFR build", hstats.buildMs);
    stages.add("HFR composite", hstats.compositeMs);
  }
  const double dofCpuMs = 1000.0 * double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  // Over the scene's background, as a resolve puts it (linear, premultiplied).
  for (glm::vec4& p : image.pixels) p += (1.0f - p.a) * scene.background;

  if (!o.output.empty()) {
    progress.stage("writing " + o.output);
    stages.timed("write", [&] { writeImage(o.output, image); });
  }
  stages.add("total", ms(total));
  progress.done();
  const std::string method =
      o.method == "rays"     ? "Rays, " + std::to_string(o.rays) + " rays a pixel, 4 layers"
      : o.method == "layers" ? "Layers, " + std::to_string(o.layers) + " CoC intervals"
                             : "HFR, " + std::to_string(o.discs) + " discs a cell";
  std::printf("scene %s, view %s, %dx%d, %d thread%s, %s\n", scene.name.c_str(), view.name.c_str(),
              frameOptions.width, frameOptions.height, threadCount(o.threads),
              threadCount(o.threads) == 1 ? "" : "s", method.c_str());
  std::printf("lens: aperture %g, focus %g, CoC radius %.1f px at infinity; ",
              double(lens.apertureDiameter()), double(lens.focusDistance()),
              double(lens.cocRadius(1e30f)));
  if (o.method == "rays")
    std::printf("%s steps, %s hits, %s rays cut at the step limit\n",
                withCommas(rstats.steps).c_str(), withCommas(rstats.hits).c_str(),
                withCommas(rstats.truncated).c_str());
  else if (o.method == "layers")
    std::printf("%d layers held fragments, largest blur radius %.1f px\n", lstats.layers,
                double(lstats.largestRadius));
  else
    std::printf("%d levels, %s discs\n", hstats.levels, withCommas(hstats.discs).c_str());
  stages.print();
  std::printf("depth of field: %.0f ms of CPU time (all threads)\n", dofCpuMs);
  if (!o.output.empty()) std::printf("wrote %s\n", o.output.c_str());
  return 0;
}

}  // namespace

CommandRun addDofCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "dof",
      "Depth of field from a view's deep image (thesis ch. 8: HFR, Rays, Layers on the CPU)");
  auto o = std::make_shared<DofOptions>();
  cmd->add_option("--scene", o->scene, "A built-in scene or a scene file")->required();
  cmd->add_option("--view", o->view, "A named view of the scene (default: its first view)");
  cmd->add_option("--method", o->method, "hfr (default), rays or layers");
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
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("-o,--output", o->output, "Output image, .png or .exr (default: none)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  return [o] { return runDof(*o); };
}

}  // namespace deepimage::cli
