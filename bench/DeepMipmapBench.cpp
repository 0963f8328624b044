// Deep image mipmapping (thesis 7.6-7.7) on the thesis's models: a 512x512 orthographic
// capture of tori, dragon and ship (the library scenes; the dragon's mesh from DEEPIMAGE_DATA),
// each fragment's eye-space normal from the geometry capture. Two things are measured:
// - construction time of all levels (2D and 3D) on 1 and 2 threads, as Google benchmarks;
// - with --curve, thesis Fig 7.20: the mean colour distance (ImageMagick's fuzz, on the 8-bit
//   sRGB values a PNG over black shows) between each composited 2D level and the same level of
//   the regular mipmap of the composited capture, and the same distance for discarding pixels;
//   then Fig 7.21 as numbers: the 3D level 2 (128x128) reprojected to an orbited view against
//   the reprojection of the 512x512 capture and against the mesh rendered from that view,
//   beside a 128x128 capture reprojected alike; and Fig 7.22 as numbers: the same with level 2
//   built and raycast with each connect function.
// Scenes whose data is missing are left out with a line saying so.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "deepimage/ImageIO.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/SceneLibrary.h"
#include "mipmap/DeepMipmap.h"
#include "mipmap/MipmapCapture.h"
#include "mipmap/RegularMipmap.h"
#include "sampling/DeepRaycast.h"
#include "util/ImageCompare.h"

namespace {

using namespace deepimage;
using namespace deepimage::mipmap;
using namespace deepimage::sampling;

constexpr int kSize = 512;
std::string gPictures;  // --pictures DIR: the images behind the numbers, as PNGs

struct Capture : GeometricCapture {
  std::string name;
  Camera camera3d;           // the capture's camera in the world
  GeometricCapture quarter;  // the same view captured at a quarter of the size
  Scene scene;
};

const std::vector<std::string>& sceneNames() {
  static const std::vector<std::string> names{"tori", "dragon", "ship"};
  return names;
}

// Built once; a scene whose data is missing maps to null.
const Capture* captureOf(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Capture>> cache;
  auto found = cache.find(name);
  if (found != cache.end()) return found->second.get();
  std::unique_ptr<Capture> c;
  try {
    const Scene scene = makeLibraryScene(name, DataPaths::fromEnvironment());
    c = std::make_unique<Capture>();
    c->camera3d = orthographicFraming(scene);
    static_cast<GeometricCapture&>(*c) = captureForMipmap(scene, c->camera3d, kSize, kSize);
    c->quarter = captureForMipmap(scene, c->camera3d, kSize / 4, kSize / 4);
    c->name = name;
    c->scene = scene;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s left out: %s\n", name.c_str(), e.what());
  }
  return (cache[name] = std::move(c)).get();
}

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void build(benchmark::State& state, const std::string& name, SamplingMode mode) {
  const Capture* c = captureOf(name);
  if (!c) {
    state.SkipWithError("scene data missing");
    return;
  }
  MipmapOptions o;
  o.mode = mode;
  o.threads = int(state.range(0));
  const double cpu0 = processCpuSeconds();
  uint64_t fragments = 0;
  for (auto _ : state) {
    const DeepMipmap mip = buildDeepMipmap(c->deep(), o);
    fragments = 0;
    for (const MipmapLevel& l : mip.levels) fragments += l.image.fragmentCount();
    benchmark::DoNotOptimize(mip.levels.data());
  }
  state.counters["cpu_ms"] =
      benchmark::Counter(1e3 * (processCpuSeconds() - cpu0) / double(state.iterations()));
  state.counters["threads"] = double(o.threads);
  state.counters["input_frags"] = double(c->image.fragmentCount());
  state.counters["level_frags"] = double(fragments);
}

// Discarding pixels: every other row and column, the top-left pixel of each tile kept.
DeepImage discardHalf(const DeepImage& image) {
  const int w = (image.width() + 1) / 2, h = (image.height() + 1) / 2;
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> frags;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const auto px = image.pixel(size_t(2 * y) * size_t(image.width()) + size_t(2 * x));
      frags.insert(frags.end(), px.begin(), px.end());
      offsets.push_back(frags.size());
    }
  return DeepImage(w, h, std::move(offsets), std::move(frags));
}

double fuzz(const Image& a, const Image& b) {
  return util::compareImages(encodeSrgbForCompare(a), encodeSrgbForCompare(b)).fuzz;
}

// Fig 7.20 as a table: one row per scene, one column per level size.
void printCurve() {
  std::printf("# Fig 7.20: fuzz of each composited level against the regular mipmap\n");
  std::printf("%-8s %-10s %10s", "scene", "method", "fragments");
  for (int s = kSize / 2; s >= 16; s /= 2) std::printf(" %8d", s);
  std::printf("\n");
  for (const std::string& name : sceneNames()) {
    const Capture* c = captureOf(name);
    if (!c) continue;
    const std::vector<Image> regular = regularMipmap(compositeSorted(c->image));
    if (!gPictures.empty())
      writePng(gPictures + "/" + name + "-original-512.png", compositeSorted(c->image));
    MipmapOptions o;
    o.mode = SamplingMode::TwoD;
    const DeepMipmap mip = buildDeepMipmap(c->deep(), o);
    std::printf("%-8s %-10s %10llu", name.c_str(), "deep-2d",
                (unsigned long long)c->image.fragmentCount());
    for (int level = 1; (kSize >> level) >= 16; ++level) {
      const Image deep = compositeSorted(mip.level(level).image);
      std::printf(" %8.4f", fuzz(deep, regular[size_t(level - 1)]));
      if (!gPictures.empty() && level == 2) {
        writePng(gPictures + "/" + name + "-mip2d-128.png", deep);
        writePng(gPictures + "/" + name + "-regular-128.png", regular[1]);
      }
    }
    std::printf("\n%-8s %-10s %10s", name.c_str(), "discard", "");
    DeepImage discarded = c->image;
    for (int level = 1; (kSize >> level) >= 16; ++level) {
      discarded = discardHalf(discarded);
      std::printf(" %8.4f", fuzz(compositeSorted(discarded), regular[size_t(level - 1)]));
      if (!gPictures.empty() && level == 2)
        writePng(gPictures + "/" + name + "-discard-128.png", compositeSorted(discarded));
    }
    std::printf("\n");
  }
}

// A perspective view orbited 30 degrees (yaw) and 15 (pitch) about the capture's target.
Camera orbitedView(const Camera& capture) {
  const glm::vec3 back = capture.eye - capture.target;
  const float distance = glm::length(back);
  const glm::vec3 w = back / distance;
  const glm::vec3 u = glm::normalize(glm::cross(capture.up, w)), v = glm::cross(w, u);
  const float yaw = glm::radians(30.0f), pitch = glm::radians(15.0f);
  Camera c;
  c.projection = Projection::Perspective;
  c.target = capture.target;
  c.up = v;
  c.eye = capture.target + distance * (std::cos(pitch) * (std::cos(yaw) * w + std::sin(yaw) * u) +
                                       std::sin(pitch) * v);
  c.fovYDegrees = 2.0f * glm::degrees(std::atan(0.5f * capture.orthoHeight / distance));
  c.nearPlane = 0.2f * distance;
  c.farPlane = 3.0f * distance;
  return c;
}

Image directRender(const Scene& scene, const Camera& view, int width, int height) {
  RasterOptions o;
  o.width = width;
  o.height = height;
  DeepImageCapture sink;
  rasterize(scene, View{"orbited", view}, o, sink);
  return referenceResolve(sink.finish(), glm::vec4(0.0f));
}

// Pixels the reference covers (alpha over 1/2) that the render leaves (nearly) empty.
double holeShare(const Image& render, const Image& reference) {
  uint64_t covered = 0, holes = 0;
  for (size_t i = 0; i < reference.pixels.size(); ++i) {
    if (reference.pixels[i].a < 0.5f) continue;
    ++covered;
    holes += render.pixels[i].a < 0.1f ? 1 : 0;
  }
  return covered ? double(holes) / double(covered) : 0.0;
}

// Fig 7.21 as numbers: a 128x128 3D deep mipmap level reprojected to an orbited view, against
// the 512x512 capture reprojected at 4x the size and box-filtered down; beside it a direct
// 128x128 capture (what discarding pixels gives) reprojected the same way.
void printReprojection() {
  constexpr int kW = 200, kH = 150;
  std::printf("\n# Fig 7.21 as numbers: %dx%d reprojection to a view orbited 30/15 degrees\n", kW,
              kH);
  std::printf("%-8s %-26s %8s %8s %8s %8s\n", "scene", "deep image (128x128)", "fuzz", "holes",
              "mesh:fuzz", "holes");
  for (const std::string& name : sceneNames()) {
    const Capture* c = captureOf(name);
    if (!c) continue;
    const Camera view = orbitedView(c->camera3d);
    const glm::mat4 toCapture = c->camera3d.viewMatrix();
    const RaycastOptions ro;
    Image reference = raycastDeepImage(c->deep(), toCapture, view, 4 * kW, 4 * kH, ro);
    reference = boxFilterHalf(boxFilterHalf(reference));
    MipmapOptions o;
    o.mode = SamplingMode::ThreeD;
    const DeepMipmap mip = buildDeepMipmap(c->deep(), o);
    const Image deep = raycastDeepImage(mip.level(2).view(), toCapture, view, kW, kH, ro);
    const Image discard = raycastDeepImage(c->quarter.deep(), toCapture, view, kW, kH, ro);
    if (!gPictures.empty()) {
      writePng(gPictures + "/" + name + "-reproject-512.png", reference);
      writePng(gPictures + "/" + name + "-reproject-mip3d.png", deep);
      writePng(gPictures + "/" + name + "-reproject-discard.png", discard);
    }
    // The mesh itself rendered from the orbited view at the reprojection's size.
    const Image mesh = directRender(c->scene, view, kW, kH);
    if (!gPictures.empty()) writePng(gPictures + "/" + name + "-direct.png", mesh);
    for (const auto& [label, image] :
         {std::pair<const char*, const Image*>{"deep mipmap 3D, level 2", &deep},
          {"captured at 128 (discard)", &discard}})
      std::printf("%-8s %-26s %8.4f %8.4f %8.4f %8.4f\n", name.c_str(), label,
                  fuzz(*image, reference), holeShare(*image, reference), fuzz(*image, mesh),
                  holeShare(*image, mesh));
    // Fig 7.22 as numbers: level 2 built and raycast with each connect function.
    for (ConnectMethod m : allConnectMethods()) {
      MipmapOptions om = o;
      om.connect = connectParamsFor(m);
      RaycastOptions rm = ro;
      rm.connect = om.connect;
      const DeepMipmap mm = buildDeepMipmap(c->deep(), om);
      const Image im = raycastDeepImage(mm.level(2).view(), toCapture, view, kW, kH, rm);
      std::printf("%-8s %-26s %8.4f %8.4f %8.4f %8.4f\n", name.c_str(),
                  ("  connect " + std::string(connectMethodName(m))).c_str(), fuzz(im, reference),
                  holeShare(im, reference), fuzz(im, mesh), holeShare(im, mesh));
    }
  }
}

// A digest of every level (fragments, normals, full-precision colour, weights) per scene and
// mode: two builds that print the same digests built the same levels, bit for bit.
void printDigests() {
  for (const std::string& name : sceneNames()) {
    const Capture* c = captureOf(name);
    if (!c) continue;
    for (SamplingMode mode : {SamplingMode::TwoD, SamplingMode::ThreeD}) {
      MipmapOptions o;
      o.mode = mode;
      const DeepMipmap mip = buildDeepMipmap(c->deep(), o);
      uint64_t h = 1469598103934665603ull;
      const auto add = [&h](const void* data, size_t bytes) {
        for (size_t i = 0; i < bytes; ++i)
          h = (h ^ static_cast<const uint8_t*>(data)[i]) * 1099511628211ull;
      };
      uint64_t fragments = 0;
      for (const MipmapLevel& l : mip.levels) {
        add(l.image.offsets().data(), l.image.offsets().size() * sizeof(uint64_t));
        add(l.image.fragments().data(), l.image.fragments().size() * sizeof(Fragment));
        add(l.geometry.data(), l.geometry.size() * sizeof(FragmentGeometry));
        add(l.colour.data(), l.colour.size() * sizeof(glm::vec4));
        add(l.weight.data(), l.weight.size() * sizeof(uint32_t));
        fragments += l.image.fragmentCount();
      }
      std::printf("%-8s %s levels %d fragments %llu digest %016llx\n", name.c_str(),
                  std::string(samplingModeName(mode)).c_str(), mip.topLevel(),
                  (unsigned long long)fragments, (unsigned long long)h);
    }
  }
}

void registerBenchmarks() {
  for (const std::string& name : sceneNames())
    for (SamplingMode mode : {SamplingMode::TwoD, SamplingMode::ThreeD})
      benchmark::RegisterBenchmark(
          ("BM_DeepMipmap/" + name + "/" + std::string(samplingModeName(mode))).c_str(),
          [name, mode](benchmark::State& s) { build(s, name, mode); })
          ->ArgName("threads")
          ->Arg(1)
          ->Arg(2)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
}

}  // namespace

int main(int argc, char** argv) {
  bool curve = false;
  std::vector<char*> args;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--digest") == 0) {
      printDigests();
      return 0;
    }
    if (std::strcmp(argv[i], "--curve") == 0)
      curve = true;
    else if (std::strcmp(argv[i], "--pictures") == 0 && i + 1 < argc)
      gPictures = argv[++i];
    else
      args.push_back(argv[i]);
  }
  if (curve) {
    printCurve();
    printReprojection();
    return 0;
  }
  int n = int(args.size());
  benchmark::Initialize(&n, args.data());
  registerBenchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
