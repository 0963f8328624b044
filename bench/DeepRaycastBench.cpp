// Raycasting a deep image (thesis 7.5): a 512x512 orthographic capture of a transparent sphere
// in front of an opaque plane, built analytically (front and back of the sphere, then the
// plane, in every pixel they cover), reprojected at 800x600 to a view orbited 30 degrees about
// the capture's target, with and without space leaping. The setup (connectivity, primitives,
// the leap grid) is timed on its own and inside each raycast, as a user of
// raycastDeepImage() pays it. Wall-clock time (the raycast runs on every TBB thread).
#include <benchmark/benchmark.h>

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
            frags.push_back({packRgba8({0.9f * u, 0.3f, 0.9f * v, 0.4f}), depth});
            geometry.push_back({encodeOctahedral(s < 0 ? n : -n)});
          }
        }
        frags.push_back({packRgba8({0.2f + 0.6f * v, 0.2f + 0.6f * u, 0.4f, 1.0f}), planeDepth});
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

void raycast(benchmark::State& state, bool leaping) {
  const Scene& s = scene();
  RaycastOptions options;
  options.spaceLeaping = leaping;
  RaycastStats stats;
  for (auto _ : state) {
    Image img = raycastDeepImage(s.view(), s.worldToCapture, orbitedView(), kWidth, kHeight,
                                 options, &stats);
    benchmark::DoNotOptimize(img.pixels.data());
  }
  state.counters["hits"] = double(stats.hits);
  state.counters["tiles"] = double(stats.tilesVisited);
  state.counters["leaps"] = double(stats.leaps);
  state.counters["primitives"] = double(stats.primitives);
}

void BM_RaycastSpaceLeaping(benchmark::State& state) {
  raycast(state, true);
}
void BM_RaycastNoSpaceLeaping(benchmark::State& state) {
  raycast(state, false);
}
BENCHMARK(BM_RaycastSpaceLeaping)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RaycastNoSpaceLeaping)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
