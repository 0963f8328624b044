// deepimage render: capture every fragment of a scene view into an LFB, resolve it exactly,
// write the image, and say what it cost.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "CommandSupport.h"
#include "Commands.h"
#include "LfbOptionsCli.h"
#include "Progress.h"
#include "Report.h"
#include "SceneOverrides.h"
#include "deepimage/ApproxOit.h"
#include "deepimage/Backend.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Technique.h"
#include "util/Timing.h"

namespace deepimage::cli {
namespace {

// Throws Error naming the first option given on the command line that only an LFB backend
// understands (layouts, techniques, MAX_FRAGS): the Embree peer keeps every hit anyway.
void refuseLfbOnlyOptions(const CLI::App& render, const BackendInfo& info) {
  for (const char* name : {"--lfb", "--technique", "--presort", "--max-memory", "--layers",
                           "--page-size", "--predict", "--max-frags"}) {
    if (render.get_option(name)->count() > 0)
      throw Error(std::string(name) + " does not apply to --backend " + info.name +
                  ": the Embree peer collects every hit of each ray and sorts it itself (no "
                  "LFB, no technique, no MAX_FRAGS)");
  }
}

struct RenderOptions {
  std::string backend = "cpu";
  std::string bvhQuality = "medium";
  std::string scene;
  std::string view;
  std::string size;
  std::string output;
  std::string statsJson;
  std::string deepOut;
  bool deepHalf = false;
  int threads = 0;
  std::string shading = "lit";
  std::string cull = "none";
  LfbCliOptions lfb;
  std::string technique = "BMA-RBS-L";
  bool presort = false;
  std::string composite = "over";
  float earlyExit = 0.0f;
  uint32_t maxFrags = 0;
  bool stats = false;
  bool quiet = false;
  std::string glInterpolation = "exact";
  std::string glResolve = "fragment";
  SceneOverrides overrides;
};

// Everything the command line says about the frame, checked before any work: a typo costs
// nothing, writes nothing.
FrameOptions frameOptions(const RenderOptions& o, const std::optional<Size>& size) {
  FrameOptions f;
  f.width = size ? size->width : 0;
  f.height = size ? size->height : 0;
  f.threads = o.threads;
  f.shading = o.shading == "unlit"      ? Shading::Unlit
              : o.shading == "uv"       ? Shading::Uv
              : o.shading == "normal"   ? Shading::Normal
              : o.shading == "constant" ? Shading::Constant
                                        : Shading::Lit;
  f.cull = o.cull == "back" ? CullMode::Back : o.cull == "front" ? CullMode::Front : CullMode::None;
  f.layout = o.lfb.parsedLayout();
  f.lfb = o.lfb.options();
  // Approximate OIT (issue 21): an approximate resolve of the same capture, on the CPU backend.
  if (isApproxTechnique(o.technique)) {
    f.approx = parseApproxTechnique(o.technique);
    if (o.presort || o.maxFrags > 0 || o.earlyExit > 0.0f || o.composite != "over")
      throw Error("--presort, --max-frags, --composite and --early-exit apply to exact techniques");
  } else {
    f.resolve.technique = parseTechnique(o.technique);
  }
  f.resolve.technique.presort = f.resolve.technique.presort || o.presort;
  f.resolve.op = o.composite == "under" ? CompositeOperator::Under : CompositeOperator::Over;
  f.resolve.earlyExitVisibility = o.earlyExit;
  f.resolve.maxFrags = o.maxFrags;
  f.resolve.threads = o.threads;
  f.keepDeepImage = !o.deepOut.empty();
  f.timeShading = o.stats;
  f.captureGeometry = !o.deepOut.empty();  // the file keeps normals for `reproject`
  f.glExactInterpolation = o.glInterpolation == "exact";
  f.glResolve = parseGlResolveStage(o.glResolve);
  f.bvhQuality = o.bvhQuality == "low"    ? EmbreeBuildQuality::Low
                 : o.bvhQuality == "high" ? EmbreeBuildQuality::High
                                          : EmbreeBuildQuality::Medium;
  return f;
}

int runRender(const BackendInfo& info, const RenderOptions& o) {
  if (!o.output.empty()) imageFormatFor(o.output);
  checkOutputs({{"-o", o.output, ""},
                {"--deep-out", o.deepOut, ".exr"},
                {"--stats-json", o.statsJson, ".json"}},
               {o.scene});
  if (!std::isfinite(o.earlyExit)) throw Error("--early-exit: expected a number in [0, 0.99]");
  if (o.earlyExit > 0.0f && o.composite != "under")
    throw Error("--early-exit needs --composite under (front to back)");
  std::optional<Size> size;
  if (!o.size.empty()) size = parseSize(o.size);
  o.overrides.check();
  FrameOptions options = frameOptions(o, size);
  // The size is the scene's unless given: check the rest with a stand-in size now.
  FrameOptions early = options;
  early.width = early.width ? early.width : 1;
  early.height = early.height ? early.height : 1;
  checkBackendOptions(info.kind, early);

  Progress progress(!o.quiet);
  StageTable stages;
  const auto total = util::Clock::now();
  auto t = util::Clock::now();
  progress.stage("loading " + o.scene);
  Scene scene = loadScene(o.scene, DataPaths::fromEnvironment());
  o.overrides.apply(scene);
  const View& view = findView(scene, o.view);
  stages.add(std::string(stage::kLoadScene), util::msSince(t));
  options.width = size ? size->width : scene.defaultWidth;
  options.height = size ? size->height : scene.defaultHeight;
  options.progress = [&progress](double f) { progress.fraction(f); };

  progress.stage(std::string("starting the ") + info.name + " backend");
  const std::unique_ptr<Backend> backend = makeBackend(info.kind);
  backend->check(options);
  for (const FrameStage& s : backend->setupStages()) stages.add(*backend, s);
  progress.stage("capturing " + view.name + " with the " + info.name + " backend");
  Frame frame;
  backend->capture(scene, view, options, frame);
  for (const FrameStage& s : frame.stages) stages.add(*backend, s);
  if (!o.deepOut.empty()) {
    // Before the resolve: RBS-G sorts the LFB in place, and the file is sorted anyway.
    progress.stage("writing " + o.deepOut);
    stages.timed(std::string(info.kind == BackendKind::Gl ? stage::kWriteDeepImageFromGpu
                                                          : stage::kWriteDeepImage),
                 [&] {
                   // With the normals and the camera where the backend kept them, so that
                   // `reproject` can read the file as geometry.
                   std::vector<uint32_t> normals;
                   const DeepImage deep = backend->readGeometricDeepImage(options, normals);
                   writeDeepExr(o.deepOut, deep, DeepExrGeometry{normals, &view.camera},
                                DeepExrOptions{o.deepHalf});
                 });
  }
  if (options.approx) {  // WBOIT's eq 10 weighs by window-space depth, over the view's range
    options.approx->nearPlane = view.camera.nearPlane;
    options.approx->farPlane = view.camera.farPlane;
  }
  progress.stage("resolving with " + techniqueName(options));
  const size_t captured = frame.stages.size();
  backend->resolve(scene.background, options, frame);
  for (size_t i = captured; i < frame.stages.size(); ++i) stages.add(*backend, frame.stages[i]);
  if (!o.output.empty()) {
    progress.stage("writing " + o.output);
    stages.timed(std::string(stage::kWriteImage), [&] { writeImage(o.output, frame.image); });
  }
  stages.add(std::string(info.kind == BackendKind::Gl ? stage::kTotalWall : stage::kTotal),
             util::msSince(total));
  progress.done();

  std::printf("scene %s, view %s, %dx%d, %s\n", scene.name.c_str(), view.name.c_str(),
              options.width, options.height, backend->describe(options).c_str());
  printFrameReport(info, options, frame, stages, *backend, o.stats);
  if (!o.statsJson.empty()) {
    writeFrameJson(o.statsJson, info, *backend, scene.name, view.name, options, frame, stages);
    std::printf("wrote %s\n", o.statsJson.c_str());
  }
  if (!o.deepOut.empty()) std::printf("wrote %s\n", o.deepOut.c_str());
  if (!o.output.empty()) std::printf("wrote %s\n", o.output.c_str());
  return 0;
}

}  // namespace

CommandRun addRenderCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("render", "Render a scene view with exact order-independent transparency");
  auto o = std::make_shared<RenderOptions>();
  cmd->add_option("--scene", o->scene,
                  "A built-in scene (see `deepimage scenes`) or a file: "
                  "OBJ, PLY, glTF/GLB or a JSON scene")
      ->required();
  addBackendOption(*cmd, o->backend);
  cmd->add_option("--bvh-quality", o->bvhQuality,
                  "--backend embree: Embree's BVH build quality, low, medium (default) or high "
                  "(spatial splits)")
      ->check(CLI::IsMember({"low", "medium", "high"}));
  cmd->add_option("--gl-interpolation", o->glInterpolation,
                  "GL only: exact (default; the CPU rasterizer's arithmetic, bit for bit) or "
                  "native (GL's own interpolation, cheaper)")
      ->check(CLI::IsMember({"exact", "native"}));
  cmd->add_option("--gl-resolve", o->glResolve,
                  "GL only: where the resolve runs, fragment (default; the thesis's full-screen "
                  "pass, BMA through the stencil buffer) or compute (dispatches, BMA through "
                  "per-interval pixel lists; the same image)")
      ->check(CLI::IsMember({"fragment", "compute"}));
  cmd->add_option("--view", o->view, "A named view of the scene (default: its first view)");
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT (default: the scene's)");
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("-o,--output", o->output, "Output image, .png or .exr (default: none)");
  cmd->add_option("--shading", o->shading,
                  "Fragment colour: lit (default), unlit, uv, normal, or constant (the "
                  "material's colour and alpha: visibility only)")
      ->check(CLI::IsMember({"lit", "unlit", "uv", "normal", "constant"}));
  cmd->add_option("--cull", o->cull, "Face culling: none (default), back or front")
      ->check(CLI::IsMember({"none", "back", "front"}));
  o->lfb.add(*cmd);
  cmd->add_option(
      "--technique", o->technique,
      "Resolve technique: BASE-IS, BASE-IMS, BASE-RBS-L, RBS-G, BMA-IS, BMA-IMS, "
      "BMA-RBS-L (default) or REFERENCE, optionally +PRESORT; or an approximation (CPU only): "
      "WBOIT:weight=eq7..eq10, MLAB:k=N, KBUFFER:k=N, AT:nodes=N, MBOIT:moments=4|6|8, "
      "MBOIT:trig=2|3|4");
  cmd->add_flag("--presort", o->presort, "Coherent presort templates per 16x16 tile");
  cmd->add_option("--composite", o->composite, "over (back to front, default) or under")
      ->check(CLI::IsMember({"over", "under"}));
  cmd->add_option("--early-exit", o->earlyExit,
                  "Under only: stop a pixel below this visibility (not exact; default off)")
      ->check(CLI::Range(0.0f, 0.99f));
  cmd->add_option("--max-frags", o->maxFrags,
                  "MAX_FRAGS: keep only the nearest N fragments per pixel and report the rest")
      ->check(CLI::Range(1u, 1u << 24));
  cmd->add_flag("--stats", o->stats,
                "Also print the LFB's memory by part and the shading's ns per fragment (with "
                "--backend embree: per hit, and the static and dynamic frame times)");
  cmd->add_option("--stats-json", o->statsJson, "Write stages, memory and counts as JSON");
  cmd->add_option("--deep-out", o->deepOut,
                  "Also write every fragment as a deep OpenEXR file (premultiplied RGBA, Z)");
  cmd->add_flag("--deep-half", o->deepHalf, "Half-float colour channels in --deep-out");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  o->overrides.add(*cmd);
  return [o, cmd] {
    const BackendInfo& info = findBackend(o->backend);
    if (!info.usesLfb) refuseLfbOnlyOptions(*cmd, info);
    if (info.kind != BackendKind::Embree && cmd->get_option("--bvh-quality")->count() > 0)
      throw Error("--bvh-quality applies to --backend embree only");
    for (const char* option : {"--gl-interpolation", "--gl-resolve"})
      if (info.kind != BackendKind::Gl && cmd->get_option(option)->count() > 0)
        throw Error(std::string(option) + " applies to --backend gl only");
    return runRender(info, *o);
  };
}

}  // namespace deepimage::cli
