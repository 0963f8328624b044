// Reprojection against the truth (docs/BENCHMARKS.md, "Reprojecting a deep image"): each scene
// captured at 512x512 with geometry from its first view, reprojected at 800x600 to that view
// orbited 30 degrees about its target (15 up), and compared with a direct render from the
// orbited view: ImageMagick's fuzz (compare's mean colour distance), the share of pixels the
// direct render covers that the reprojection leaves empty (holes), and the share of pixels it
// fills where the direct render is empty (false fill); for every connect function and the
// quads baseline, then the raycast time with and without space leaping. Usage:
//   deepimage_reproject_quality [scene ...]   (default: tori dragon ship)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <string>
#include <vector>

#include "deepimage/Lfb.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/Technique.h"
#include "sampling/DeepRaycast.h"
#include "sampling/GeometryCapture.h"
#include "util/ImageCompare.h"

using namespace deepimage;
using namespace deepimage::sampling;

namespace {

Camera orbit(const Camera& c, float yawDeg, float pitchDeg) {
  Camera o = c;
  const glm::vec3 up = glm::normalize(c.up);
  glm::vec3 offset = glm::vec3(glm::rotate(glm::mat4(1.0f), glm::radians(yawDeg), up) *
                               glm::vec4(c.eye - c.target, 0.0f));
  const glm::vec3 right = glm::normalize(glm::cross(up, offset));
  offset = glm::vec3(glm::rotate(glm::mat4(1.0f), glm::radians(-pitchDeg), right) *
                     glm::vec4(offset, 0.0f));
  o.eye = c.target + offset;
  return o;
}

// The process's CPU time, all threads: on a loaded machine, what idle cores would take.
double cpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-3 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double msSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> scenes;
  for (int i = 1; i < argc; ++i) scenes.push_back(argv[i]);
  if (scenes.empty()) scenes = {"tori", "dragon", "ship"};
  const int kCapture = 512, kW = 800, kH = 600;
  std::printf(
      "| scene | method | fuzz | holes | false fill | lost pixels |\n|---|---|---|---|---|---|\n");
  std::vector<std::string> timing;
  for (const std::string& name : scenes) {
    const Scene scene = makeLibraryScene(name, DataPaths::fromEnvironment());
    const View& view = scene.views.front();
    RasterOptions raster;
    raster.width = raster.height = kCapture;
    const GeometricCapture capture = captureGeometry(scene, view, LfbLayout::Linearized, raster);
    const Camera orbited = orbit(view.camera, 30.0f, 15.0f);
    // The truth: a direct render of the orbited view, resolved over nothing.
    RasterOptions direct;
    direct.width = kW;
    direct.height = kH;
    const std::unique_ptr<Lfb> lfb = makeLfb(LfbLayout::Linearized);
    captureLfb(*lfb, scene, View{"orbit", orbited}, direct);
    ResolveOptions resolve;
    resolve.technique = parseTechnique("BMA-RBS-L");
    const Image truth = resolveLfb(*lfb, glm::vec4(0.0f), resolve);

    std::vector<std::pair<std::string, RaycastOptions>> runs;
    for (ConnectMethod m : allConnectMethods()) {
      RaycastOptions o;
      o.connect = connectParamsFor(m);
      runs.emplace_back(std::string(connectMethodName(m)), o);
    }
    RaycastOptions quads;
    quads.quadsOnly = true;
    runs.emplace_back("quads", quads);
    for (const auto& [method, options] : runs) {
      const DeepRaycaster raycaster(capture.deep(), options);
      const Image got = raycaster.render(capture.worldToCapture(), orbited, kW, kH);
      const util::ImageDifference d = util::compareImages(got, truth);
      uint64_t covered = 0, holes = 0, falseFill = 0;
      for (size_t i = 0; i < got.pixels.size(); ++i) {
        const bool t = truth.pixels[i].a > 0.0f, g = got.pixels[i].a > 0.0f;
        covered += t;
        holes += t && !g;
        falseFill += g && !t;
      }
      std::printf("| %s | %s | %.4f | %.2f%% | %.2f%% | %.2f%% |\n", name.c_str(), method.c_str(),
                  d.fuzz, 100.0 * double(holes) / double(covered),
                  100.0 * double(falseFill) / double(got.pixels.size()),
                  100.0 * raycaster.setupStats().lostPixelShare());
    }
    for (bool leap : {true, false}) {
      RaycastOptions o;
      o.spaceLeaping = leap;
      auto t = std::chrono::steady_clock::now();
      const DeepRaycaster raycaster(capture.deep(), o);
      const double setup = msSince(t);
      std::vector<double> times, cpu;
      for (int r = 0; r < 3; ++r) {
        t = std::chrono::steady_clock::now();
        const double c0 = cpuMs();
        raycaster.render(capture.worldToCapture(), orbited, kW, kH);
        times.push_back(msSince(t));
        cpu.push_back(cpuMs() - c0);
      }
      std::sort(times.begin(), times.end());
      std::sort(cpu.begin(), cpu.end());
      char line[256];
      std::snprintf(line, sizeof line, "| %s | %s | %llu | %.0f | %.0f | %.0f |", name.c_str(),
                    leap ? "on" : "off",
                    static_cast<unsigned long long>(capture.image.fragmentCount()), setup, times[1],
                    cpu[1]);
      timing.push_back(line);
    }
    std::fflush(stdout);
  }
  std::printf(
      "\n| scene | space leaping | fragments | setup ms | raycast ms (median of 3) | raycast CPU "
      "ms, all threads |\n|---|---|---|---|---|---|\n");
  for (const std::string& l : timing) std::printf("%s\n", l.c_str());
  return 0;
}
