// deepimage reproject: a deep OpenEXR file of a geometry capture (render --deep-out) seen from
// a new camera, by raycasting the surfaces its fragments' connectivity implies (thesis 7.5,
// docs/CONNECTIVITY.md). The new camera is a named view of a scene, an explicit look-at, or the
// capture's camera orbited about its target.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "CommandSupport.h"
#include "Commands.h"
#include "Progress.h"
#include "deepimage/AtomicFile.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "sampling/DeepRaycast.h"

namespace deepimage::cli {
namespace {

struct ReprojectOptions {
  std::string input;
  std::string output;
  std::string scene;
  std::string view;
  std::string eye, target, up;
  float fov = 0.0f;
  std::string orbit;
  std::string connect = "half-vector";
  bool noSpaceLeaping = false;
  bool quads = false;
  std::string size;
  std::string background = "0,0,0,0";
  std::string json;
  int level = 0;
  bool quiet = false;
};

// "a,b,c..." as n finite numbers; throws Error naming the option otherwise.
std::vector<float> parseNumbers(const std::string& option, const std::string& text, size_t n) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  return parseNumberList(text, n, -kInf, kInf,
                         Error(option + ": expected " + std::to_string(n) +
                               " numbers separated by commas, got '" + text + "'"));
}

glm::vec3 parseVec3(const std::string& option, const std::string& text) {
  const std::vector<float> v = parseNumbers(option, text, 3);
  return {v[0], v[1], v[2]};
}

// The capture's eye turned about its target: yaw about the up axis, then pitch towards it.
Camera orbited(const Camera& capture, float yawDegrees, float pitchDegrees) {
  Camera c = capture;
  const glm::vec3 up = glm::normalize(capture.up);
  glm::vec3 offset = capture.eye - capture.target;
  offset = glm::vec3(glm::rotate(glm::mat4(1.0f), glm::radians(yawDegrees), up) *
                     glm::vec4(offset, 0.0f));
  const glm::vec3 right = glm::cross(up, offset);
  if (glm::length(right) > 0.0f)
    offset =
        glm::vec3(glm::rotate(glm::mat4(1.0f), glm::radians(-pitchDegrees), glm::normalize(right)) *
                  glm::vec4(offset, 0.0f));
  c.eye = capture.target + offset;
  return c;
}

void checkView(const Camera& c) {
  const glm::vec3 forward = c.target - c.eye;
  const bool finite = std::isfinite(glm::dot(forward, forward)) &&
                      std::isfinite(glm::dot(c.up, c.up)) && std::isfinite(glm::dot(c.eye, c.eye));
  if (!finite || !(glm::length(forward) > 0.0f))
    throw Error("degenerate view: the eye and the target are the same point");
  if (!(glm::length(glm::cross(glm::normalize(forward), c.up)) > 1e-6f))
    throw Error("degenerate view: the up vector is zero or along the view direction");
  if (c.projection == Projection::Perspective && !(c.fovYDegrees > 0.0f && c.fovYDegrees < 180.0f))
    throw Error("degenerate view: --fov must be between 0 and 180 degrees, not " +
                std::to_string(c.fovYDegrees));
}

int runReproject(const ReprojectOptions& o) {
  // Everything that can be refused is refused before reading the file or writing anything.
  checkOutputs({{"-o", o.output, ""}, {"--json", o.json, ".json"}}, {o.input});
  imageFormatFor(o.output);
  const sampling::ConnectParams connect =
      sampling::connectParamsFor(sampling::parseConnectMethod(o.connect));
  const Size size = o.size.empty() ? Size{} : parseSize(o.size);
  const glm::vec4 background = [&] {
    const std::vector<float> v = parseNumbers("--background", o.background, 4);
    return glm::vec4(v[0], v[1], v[2], v[3]);
  }();
  if (!o.orbit.empty() && !o.scene.empty())
    throw Error("--orbit turns the capture's camera; it cannot be combined with --scene");
  if (!o.view.empty() && o.scene.empty()) throw Error("--view names a view of --scene");
  std::vector<float> orbit;
  if (!o.orbit.empty()) orbit = parseNumbers("--orbit", o.orbit, 2);
  if (o.fov != 0.0f && !(o.fov > 0.0f && o.fov < 180.0f))
    throw Error("degenerate view: --fov must be between 0 and 180 degrees, not " +
                std::to_string(o.fov));
  std::optional<glm::vec3> eye, target, up;
  if (!o.eye.empty()) eye = parseVec3("--eye", o.eye);
  if (!o.target.empty()) target = parseVec3("--target", o.target);
  if (!o.up.empty()) up = parseVec3("--up", o.up);
  std::optional<Scene> scene;
  if (!o.scene.empty()) scene = loadScene(o.scene, DataPaths::fromEnvironment());

  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  Progress progress(!o.quiet);
  progress.stage("reading " + o.input);
  DeepReadOptions read;
  read.progress = [&progress](double f) { progress.fraction(f); };
  read.part = o.level;
  DeepReadReport report;
  std::vector<uint32_t> normals;
  auto t = Clock::now();
  const DeepImage image = readDeepExr(o.input, normals, &report, read);
  const double readMs = ms(t);
  if (!report.camera)
    throw FileError(o.input,
                    "has no capture camera (deepimage: attributes); write it with "
                    "`deepimage render --deep-out`");
  if (normals.empty())
    throw FileError(o.input,
                    std::string("has no usable normals (") +
                        (report.normals ? "volume samples or no camera" : "no N.X, N.Y, N.Z") +
                        "); write it with `deepimage render --deep-out`");
  const Camera capture = *report.camera;

  // The new camera.
  Camera view = capture;
  if (scene) view = findView(*scene, o.view).camera;
  if (!orbit.empty()) view = orbited(capture, orbit[0], orbit[1]);
  if (eye || target || up || o.fov != 0.0f) {
    if (!scene && orbit.empty() && (eye || target)) {
      // An explicit look-at is a perspective camera.
      view.projection = Projection::Perspective;
      if (capture.projection == Projection::Orthographic) view.fovYDegrees = 45.0f;
    }
    if (eye) view.eye = *eye;
    if (target) view.target = *target;
    if (up) view.up = *up;
    if (o.fov != 0.0f) view.fovYDegrees = o.fov;
  }
  checkView(view);
  const int width = size.width ? size.width : image.width();
  const int height = size.height ? size.height : image.height();

  sampling::GeometricDeepImage deep{
      image, {}, sampling::CaptureCamera::from(capture, image.width(), image.height())};
  static_assert(sizeof(sampling::FragmentGeometry) == sizeof(uint32_t));
  deep.geometry = std::span<const sampling::FragmentGeometry>(
      reinterpret_cast<const sampling::FragmentGeometry*>(normals.data()), normals.size());
  sampling::RaycastOptions options;
  options.connect = connect;
  options.quadsOnly = o.quads;
  options.spaceLeaping = !o.noSpaceLeaping;
  progress.stage(o.quads ? "building quads" : "connecting fragments (" + o.connect + ")");
  t = Clock::now();
  const sampling::DeepRaycaster raycaster(deep, options);
  const double setupMs = ms(t);
  progress.stage("raycasting " + std::to_string(width) + "x" + std::to_string(height));
  t = Clock::now();
  sampling::RaycastStats stats;
  Image out = raycaster.render(capture.viewMatrix(), view, width, height, &stats);
  const double renderMs = ms(t);
  for (glm::vec4& p : out.pixels) p += (1.0f - p.a) * background;
  progress.stage("writing " + o.output);
  writeImage(o.output, out);
  progress.done();

  if (!o.json.empty()) {
    nlohmann::json j;
    j["input"] = o.input;
    j["output"] = o.output;
    j["width"] = width;
    j["height"] = height;
    j["connect"] = o.quads ? "quads" : o.connect;
    j["space_leaping"] = !o.noSpaceLeaping;
    j["read_ms"] = readMs;
    j["setup_ms"] = setupMs;
    j["render_ms"] = renderMs;
    j["primitives"] = stats.primitives;
    j["lonely_fragments"] = stats.lonelyFragments;
    j["covered_pixels"] = stats.coveredPixels;
    j["lost_pixels"] = stats.lostPixels;
    j["lost_pixel_share"] = stats.lostPixelShare();
    j["hits"] = stats.hits;
    j["eye"] = {view.eye.x, view.eye.y, view.eye.z};
    j["target"] = {view.target.x, view.target.y, view.target.z};
    io::writeAtomically(o.json, [&](const std::filesystem::path& temp) {
      std::ofstream f(temp);
      f << j.dump(2) << "\n";
      if (!f) throw FileError(o.json, "cannot write");
    });
  }
  if (!o.quiet) {
    std::printf(
        "%s: %dx%d capture, %llu fragments -> %dx%d, %s%s\n", o.input.c_str(), image.width(),
        image.height(), static_cast<unsigned long long>(image.fragmentCount()), width, height,
        o.quads ? "quads" : o.connect.c_str(), o.noSpaceLeaping ? ", no space leaping" : "");
    std::printf(
        "primitives: %llu; fragments connected to nothing: %llu (%.2f%% of covered "
        "pixels lost)\n",
        static_cast<unsigned long long>(stats.primitives),
        static_cast<unsigned long long>(stats.lonelyFragments), 100.0 * stats.lostPixelShare());
    std::printf("read %.1f ms, setup %.1f ms, raycast %.1f ms\n", readMs, setupMs, renderMs);
    std::printf("wrote %s\n", o.output.c_str());
  }
  return 0;
}

}  // namespace

CommandRun addReprojectCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "reproject", "Raycast a deep OpenEXR geometry capture (render --deep-out) from a new camera");
  auto o = std::make_shared<ReprojectOptions>();
  cmd->add_option("input", o->input, "A deep OpenEXR file with normals and a capture camera")
      ->required();
  cmd->add_option("-o,--output", o->output, "The reprojected image (.png or .exr)")->required();
  cmd->add_option("--scene", o->scene, "Take the new camera from a view of this scene");
  cmd->add_option("--view", o->view, "The view of --scene (default: its first)");
  cmd->add_option("--eye", o->eye, "The new camera's eye x,y,z (a perspective look-at)");
  cmd->add_option("--target", o->target, "The new camera's target x,y,z");
  cmd->add_option("--up", o->up, "The new camera's up x,y,z");
  cmd->add_option("--fov", o->fov, "The new camera's vertical field of view in degrees");
  cmd->add_option("--orbit", o->orbit,
                  "YAW,PITCH: the capture's camera turned about its target, in degrees");
  cmd->add_option("--connect", o->connect,
                  "Connect function: half-vector (default), depth, normal, depth-normal, mark97, "
                  "frey13");
  cmd->add_flag("--quads", o->quads,
                "Each fragment a projection-aligned quad (the naive baseline, thesis Fig 7.1a)");
  cmd->add_flag("--no-space-leaping", o->noSpaceLeaping, "Walk every tile along each ray");
  cmd->add_option("--size", o->size, "Output size WxH (default: the capture's)");
  cmd->add_option("--background", o->background,
                  "Linear premultiplied r,g,b,a under the result (default 0,0,0,0)");
  cmd->add_option("--json", o->json, "Also write the timings and connectivity counts as JSON");
  cmd->add_option("--level", o->level,
                  "The level of a `deepimage mipmap` file (its part; default 0)");
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors");
  return [o] { return runReproject(*o); };
}

}  // namespace deepimage::cli
