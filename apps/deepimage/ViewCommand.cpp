// deepimage view: the interactive viewer (issue 22), a window over the same backends, options
// and stage names as `render`; and its scripted mode, which runs the same code without a person.
#include <cstdio>
#include <filesystem>
#include <optional>

#include "CommandSupport.h"
#include "Commands.h"
#include "ViewerScript.h"
#include "ViewerSettings.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#if DEEPIMAGE_HAVE_VIEWER
#include "Viewer.h"
#endif

namespace deepimage::cli {
namespace {

struct ViewOptions {
  std::string scene;
  std::string view;
  std::string backend = "cpu";
  std::string size = "960x540";
  std::string script;
  std::string lfb = "linearized";
  std::string technique = "BMA-RBS-L";
  bool presort = false;
  uint32_t maxFrags = 0;
  std::string shading = "lit";
  std::string composite = "over";
  int threads = 0;
  bool overlay = false;
  int frames = 0;
  bool exit = false;
  bool noPanel = false;
};

int runView(const ViewOptions& o) {
  viewer::ViewerSettings settings;
  // The same names as the panel and scripts take: one place checks them.
  viewer::setSetting(settings, "backend", o.backend);
  viewer::setSetting(settings, "lfb", o.lfb);
  viewer::setSetting(settings, "technique", o.technique);
  settings.presort = o.presort;
  settings.maxFrags = o.maxFrags;
  viewer::setSetting(settings, "shading", o.shading);
  viewer::setSetting(settings, "composite", o.composite);
  settings.threads = o.threads;
  settings.overlay = o.overlay;
  const Size size = parseSize(o.size);
  viewer::frameOptions(settings, size.width, size.height);  // refuses what the backend cannot run
  if (o.exit && o.frames == 0 && o.script.empty())
    throw Error("--exit needs --frames N or --script FILE (otherwise the window never closes)");
#if !DEEPIMAGE_HAVE_VIEWER
  throw Error(
      "this build of deepimage has no viewer (built without GLFW and Dear ImGui: "
      "scripts/install-deps.sh installs them, then rebuild)");
#else
  if (o.script.empty()) viewer::checkDisplay();  // before the scene loads (a script first)
  Scene scene = loadScene(o.scene, DataPaths::fromEnvironment());
  viewer::ViewerLaunch launch;
  launch.scene = &scene;
  launch.start = findView(scene, o.view);
  launch.settings = settings;
  launch.width = size.width;
  launch.height = size.height;
  launch.frames = o.frames;
  launch.exit = o.exit;
  launch.panel = !o.noPanel;
  if (!o.script.empty()) {
    launch.script = viewer::readViewerScript(o.script, scene, launch.start.camera);
    if (o.frames > 0) throw Error("--frames and --script: the script says how many frames");
    std::vector<OutputFile> outputs;
    for (const std::string& path : launch.script->outputs()) {
      const std::string ext = std::filesystem::path(path).extension().string();
      if (ext != ".json") imageFormatFor(path);  // a screenshot or a deep image: .png or .exr
      outputs.push_back({"--script", path, ext == ".json" ? ".json" : ""});
    }
    checkOutputs(outputs, {o.scene, o.script});
  }
  return viewer::runViewer(launch);
#endif
}

}  // namespace

CommandRun addViewCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "view",
      "Fly through a scene in a window: switch techniques and layouts, watch the stage "
      "times and depth complexity (a --script runs it without a person)");
  auto o = std::make_shared<ViewOptions>();
  cmd->add_option("--scene", o->scene, "A built-in scene or a scene file, as render takes")
      ->required();
  cmd->add_option("--view", o->view, "The view the cameras start at (default: the first)");
  addBackendOption(*cmd, o->backend, {"cpu", "gl"});
  cmd->add_option("--size", o->size,
                  "The window's starting size WIDTHxHEIGHT (default 960x540); "
                  "frames follow the window");
  cmd->add_option("--lfb", o->lfb, "LFB layout to start with (as render's --lfb)");
  cmd->add_option("--technique", o->technique, "Exact technique to start with (default BMA-RBS-L)");
  cmd->add_flag("--presort", o->presort, "Coherent presort templates per 16x16 tile");
  cmd->add_option("--max-frags", o->maxFrags, "MAX_FRAGS to start with (0: keep every fragment)")
      ->check(CLI::Range(0u, 1u << 24));
  cmd->add_option("--shading", o->shading, "lit (default), unlit, uv, normal or constant");
  cmd->add_option("--composite", o->composite, "over (default) or under");
  cmd->add_option("--threads", o->threads, "CPU worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--overlay", o->overlay, "Start with the depth-complexity false colour shown");
  cmd->add_option("--script", o->script,
                  "A JSON script: camera keyframes, setting changes and screenshots at given "
                  "frames (docs/VIEWER.md)");
  cmd->add_option("--frames", o->frames,
                  "Render this many frames, one after another, then "
                  "print the frame rate")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_flag("--exit", o->exit, "Close the window after --frames or the script");
  cmd->add_flag("--no-panel", o->noPanel, "No ImGui panel (F1 toggles it)");
  return [o] { return runView(*o); };
}

}  // namespace deepimage::cli
