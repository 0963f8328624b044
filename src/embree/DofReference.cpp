// The DoF reference: N peer frames, one per lens sample, averaged
// (include/deepimage/DofReference.h). One lens point for the whole frame, as an accumulation buffer
// does: a sample is a pinhole camera at that point of the aperture with its frustum sheared to keep
// the focus plane (EmbreeOptions::lensPoint), so the peer's exact transparency, shading and
// shared-edge rules apply unchanged.
#include "deepimage/DofReference.h"

#include <chrono>
#include <cmath>
#include <map>
#include <string>

#include "deepimage/DofHdr.h"
#include "deepimage/Error.h"
#include "util/ImageCompare.h"

namespace deepimage {
namespace {

using Clock = std::chrono::steady_clock;

double radicalInverse(uint32_t i, uint32_t base) {
  double inverse = 1.0 / base, f = inverse, r = 0.0;
  for (; i > 0; i /= base, f *= inverse) r += f * double(i % base);
  return r;
}

bool powerOfTwo(int n) {
  return n > 0 && (n & (n - 1)) == 0;
}

Image meanOf(const std::vector<glm::vec4>& sum, int width, int height, int n) {
  Image mean(width, height);
  const float inv = 1.0f / float(n);
  for (size_t p = 0; p < sum.size(); ++p) mean.pixels[p] = sum[p] * inv;
  return mean;
}

}  // namespace

glm::vec2 lensSample(int i) {
  const double a = 2.0 * radicalInverse(uint32_t(i) + 1u, 2) - 1.0;
  const double b = 2.0 * radicalInverse(uint32_t(i) + 1u, 3) - 1.0;
  if (a == 0.0 && b == 0.0) return glm::vec2(0.0f);
  constexpr double kQuarter = 0.7853981633974483;  // pi / 4
  double r, phi;
  if (std::abs(a) > std::abs(b)) {
    r = a, phi = kQuarter * (b / a);
  } else {
    r = b, phi = 2.0 * kQuarter - kQuarter * (a / b);
  }
  return glm::vec2(float(r * std::cos(phi)), float(r * std::sin(phi)));
}

DofReferenceScene::DofReferenceScene(const Scene& scene, int threads)
    : mEmissionScale(0.0f),
      mEmissionScene(emissionScene(scene, &mEmissionScale)),
      mColour(std::make_unique<EmbreeScene>(scene, EmbreeBuildQuality::Medium, threads)) {
  if (mEmissionScale > 0.0f)
    mEmission = std::make_unique<EmbreeScene>(mEmissionScene, EmbreeBuildQuality::Medium, threads);
}

DofReferenceScene::~DofReferenceScene() = default;

double DofReferenceScene::buildMs() const {
  return mColour->buildMs() + (mEmission ? mEmission->buildMs() : 0.0);
}

Image renderDofReference(const DofReferenceScene& traced, const View& view, const ThinLens& lens,
                         const DofReferenceOptions& options, DofReferenceStats* stats) {
  if (options.samples < 1 || options.samples > 1 << 20)
    throw Error("lens samples: " + std::to_string(options.samples) +
                " is out of range (1 to 1048576)");
  if (view.camera.projection != Projection::Perspective)
    throw Error("view '" + view.name +
                "' is orthographic: depth of field needs a perspective view");
  const int n = options.samples;
  const auto start = Clock::now();
  EmbreeOptions peer;
  peer.width = options.width;
  peer.height = options.height;
  peer.threads = options.threads;
  peer.shading = options.shading;
  peer.lensFocus = lens.focusDistance();
  const float radius = 0.5f * lens.apertureDiameter();

  DofReferenceStats s;
  s.samples = n;
  s.buildMs = traced.buildMs();
  std::vector<glm::vec4> sum;
  // Means kept until the count that doubles them arrives.
  std::map<int, Image> kept;
  for (int i = 0; i < n; ++i) {
    peer.lensPoint = radius * lensSample(i);
    if (options.progress)
      peer.progress = [&, i](double f) { options.progress((double(i) + f) / double(n)); };
    const EmbreeResult frame = traced.colour().render(view, peer);
    s.hits += frame.stats.totalHits;
    if (sum.empty()) sum.assign(frame.image.pixels.size(), glm::vec4(0.0f));
    for (size_t p = 0; p < sum.size(); ++p) sum[p] += frame.image.pixels[p];
    if (traced.emission()) {
      // The light above the 8-bit colour, through the same lens point (DofHdr.h).
      peer.progress = nullptr;
      const EmbreeResult extra = traced.emission()->render(view, peer);
      s.hits += extra.stats.totalHits;
      const float k = traced.emissionScale();
      for (size_t p = 0; p < sum.size(); ++p) sum[p] += k * extra.image.pixels[p];
    }
    const int count = i + 1;
    const bool doubling = count > 1 && (powerOfTwo(count) || count == n);
    if (!doubling && count != n / 2 && count != 1) continue;
    Image mean = meanOf(sum, peer.width, peer.height, count);
    if (doubling) {
      const auto half = kept.find(count / 2);
      const util::ImageDifference d = util::compareImages(half->second, mean);
      s.convergence.push_back({count, d.rmse, d.psnr});
      if (half->first != n / 2 || count == n) kept.erase(half);
    }
    if (count == n) {
      s.renderMs = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
      if (stats) *stats = s;
      return mean;
    }
    // Wanted later as the half of 2 * count or of n.
    if ((powerOfTwo(count) && 2 * count <= n) || count == n / 2)
      kept.emplace(count, std::move(mean));
  }
  throw Error("lens samples: none rendered");  // not reached: n >= 1
}

Image renderDofReference(const Scene& scene, const View& view, const ThinLens& lens,
                         const DofReferenceOptions& options, DofReferenceStats* stats) {
  const DofReferenceScene traced(scene, options.threads);
  return renderDofReference(traced, view, lens, options, stats);
}

}  // namespace deepimage
