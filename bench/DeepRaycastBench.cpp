// Raycasting a deep image (thesis 7.5): a 512x512 orthographic capture of a transparent sphere
// in front of an opaque plane, built analytically (front and back of the sphere, then the
// plane, in every pixel they cover), reprojected at 800x600 to a view orbited 30 degrees about
// the capture's target, with and without space leaping. Setup (connectivity, primitives, the
// leap grid: once per deep image) and render (the rays: once per view) are timed apart.
// Times are wall clock (the work runs on every TBB thread); cpu_ms is the process's CPU time
// per iteration, all threads, which on a loaded machine says what idle cores would take.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <vector>

#include "deepimage/Composite.h"
#include "sampling/DeepRaycast.h"

namespace {

using namespace deepimage;
using namespace deepimage::sampling;

constexpr int kCapture = 512;
constexpr int kWidth = 800, kHeight = 600;

Camera captureCamera() {
  Camera c;
  c.projection = Projection::Orthographic;
  c.eye = {0, 0, 10};
  c.target = {0, 0, 0};
  c.orthoHeight = 4.0f;
  return c;
}

Camera orbitedView() {
  Camera c;
  c.projection = Projection::Perspective;
  const float yaw = glm::radians(30.0f), pitch = glm::radians(15.0f);
  c.eye = 7.0f * glm::vec3(std::sin(yaw) * std::cos(pitch), std::sin(pitch),
                           std::cos(yaw) * std::cos(pitch));
  c.target = {0, 0, 0};
  c.fovYDegrees = 45.0f;
  return c;
}

// Sphere of radius 1.2 at z = 0.5 (alpha 0.4) over the plane z = -1 (opaque), both with colour
// varying smoothly over the image.
struct Scene {
  DeepImage image;
  std::vector<FragmentGeometry> geometry;
  CaptureCamera camera = CaptureCamera::from(captureCamera(), kCapture, kCapture);
  glm::mat4 worldToCapture = captureCamera().viewMatrix();

  Scene() {
    std::vector<uint64_t> offsets{0};
    std::vector<Fragment> frags;
    const glm::vec3 centre(0, 0, 0.5f - 10.0f);  // eye space
    const float radius = 1.2f, planeDepth = 11.0f;
    for (int y = 0; y < kCapture; ++y)
      for (int x = 0; x < kCapture; ++x) {
        const glm::vec3 p = camera.pixelCentre(x, y, 0.0f);
        const float u = float(x) / kCapture, v = float(y) / kCapture;
        const glm::vec2 d(p.x - centre.x, p.y - centre.y);
        const float h2 = radius * radius - glm::dot(d, d);
        if (h2 > 0.0f) {
          const float h = std::sqrt(h2);
          for (float s : {-1.0f, 1.0f}) {  // front (nearer the eye), then back
            const float depth = -centre.z + s * h;
            const glm::vec3 n = glm::normalize(glm::vec3(d, -s * h));
            frags.push_back({packSrgb8Alpha8({0.9f * u, 0.3f, 0.9f * v, 0.4f}), depth});
            geometry.push_back({encodeOctahedral(s < 0 ? n : -n)});
          }
        }
        frags.push_back({packSrgb8Alpha8({0.2f + 0.6f * v, 0.2f + 0.6f * u, 0.4f, 1.0f}), planeDepth});
        geometry.push_back({encodeOctahedral({0, 0, 1})});
        offsets.push_back(frags.size());
      }
    image = DeepImage(kCapture, kCapture, std::move(offsets), std::move(frags));
  }
  GeometricDeepImage view() const { return {image, geometry, camera}; }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// CPU seconds of the whole process (every thread), so a loaded machine's figure can be read
// as the time the work would take on idle cores.
double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

RaycastOptions options(bool leaping, int cellPixels = 8, int depthCells = 0) {
  RaycastOptions o;
  o.spaceLeaping = leaping;
  o.leapCellPixels = cellPixels;
  o.leapDepthCells = depthCells;
  return o;
}

void report(benchmark::State& state, double cpu0, const RaycastStats& stats) {
  state.counters["cpu_ms"] =
      benchmark::Counter(1e3 * (processCpuSeconds() - cpu0) / double(state.iterations()));
  state.counters["threads"] = double(tbb::this_task_arena::max_concurrency());
  state.counters["hits"] = double(stats.hits);
  state.counters["tiles"] = double(stats.tilesVisited);
  state.counters["leaps"] = double(stats.leaps);
}

// Connectivity, primitives and (with leaping) the grid: once per deep image.
void setup(benchmark::State& state, bool leaping) {
  const Scene& s = scene();
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) {
    DeepRaycaster r(s.view(), options(leaping));
    benchmark::DoNotOptimize(&r);
  }
  report(state, cpu0, {});
}

// The rays alone: once per view.
void render(benchmark::State& state, bool leaping) {
  const Scene& s = scene();
  const DeepRaycaster r(s.view(), options(leaping, int(state.range(0)), int(state.range(1))));
  RaycastStats stats;
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) {
    Image img = r.render(s.worldToCapture, orbitedView(), kWidth, kHeight, &stats);
    benchmark::DoNotOptimize(img.pixels.data());
  }
  report(state, cpu0, stats);
}

void BM_SetupSpaceLeaping(benchmark::State& state) {
  setup(state, true);
}
void BM_SetupNoSpaceLeaping(benchmark::State& state) {
  setup(state, false);
}
void BM_RenderSpaceLeaping(benchmark::State& state) {
  render(state, true);
}
void BM_RenderNoSpaceLeaping(benchmark::State& state) {
  render(state, false);
}
BENCHMARK(BM_SetupSpaceLeaping)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SetupNoSpaceLeaping)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderSpaceLeaping)
    ->Args({8, 0})
    ->Args({4, 0})
    ->Args({16, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RenderNoSpaceLeaping)->Args({8, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
