// The ray-traced depth-of-field reference (DofReference.h) on small hand-built scenes with known
// answers: the thin lens's focus plane stays sharp, a point spreads over a disc of its CoC, a
// wall keeps its colour to the image's edges, and the mean converges as samples double.
#include <gtest/gtest.h>

#include <cmath>

#include "deepimage/DofReference.h"
#include "deepimage/Error.h"

namespace deepimage {
namespace {

constexpr int kSize = 48;

// Looking down -z from the origin with a 90 degree field of view: at eye depth u a pixel is
// 2u / kSize world units, and with focus F = 1 the CoC radius is r = A kSize (u - 1) / (4u).
View lensView() {
  View v;
  v.name = "lens";
  v.camera.eye = glm::vec3(0.0f);
  v.camera.target = glm::vec3(0.0f, 0.0f, -1.0f);
  v.camera.fovYDegrees = 90.0f;
  v.camera.nearPlane = 0.05f;
  v.camera.farPlane = 50.0f;
  return v;
}

ThinLens lensFor(float radius, float u) {
  const float aperture = radius * 4.0f * u / (float(kSize) * std::abs(u - 1.0f));
  return ThinLens({.apertureDiameter = aperture, .focusDistance = 1.0f}, 90.0f, kSize);
}

// World x or y at eye depth u of window coordinate p (pixels, y down for y).
float worldAt(float p, float u) {
  return (2.0f * p / float(kSize) - 1.0f) * u;
}

void addQuad(Scene& s, glm::vec2 lo, glm::vec2 hi, float u, glm::vec4 color) {
  Mesh m;
  m.positions = {{lo.x, lo.y, -u}, {hi.x, lo.y, -u}, {hi.x, hi.y, -u}, {lo.x, hi.y, -u}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = uint32_t(s.materials.size());
  s.materials.push_back(Material{"quad", color, 1.0f, -1});
  s.meshes.push_back(std::move(m));
  s.instances.push_back(Instance{uint32_t(s.meshes.size() - 1), glm::mat4(1.0f), std::nullopt});
}

// A checkerboard of 3-pixel cells at depth u, its edges a quarter pixel off the pixel centres.
void addChecker(Scene& s, float u, float alpha) {
  const glm::vec4 palette[4] = {{0.9f, 0.2f, 0.1f, alpha},
                                {0.1f, 0.6f, 0.9f, alpha},
                                {0.95f, 0.9f, 0.3f, alpha},
                                {0.2f, 0.25f, 0.3f, alpha}};
  for (int cy = 0; cy < kSize / 3; ++cy)
    for (int cx = 0; cx < kSize / 3; ++cx) {
      const float x0 = 3.0f * float(cx) + 0.25f, y0 = 3.0f * float(cy) + 0.25f;
      addQuad(s, {worldAt(x0, u), worldAt(y0, u)}, {worldAt(x0 + 3.0f, u), worldAt(y0 + 3.0f, u)},
              u, palette[(cx * 7 + cy * 3 + cx * cy) % 4]);
    }
}

DofReferenceOptions options(int samples) {
  DofReferenceOptions o;
  o.width = kSize;
  o.height = kSize;
  o.samples = samples;
  o.threads = 2;
  o.shading = Shading::Unlit;
  return o;
}

Image pinhole(const Scene& scene, const View& view) {
  EmbreeOptions o;
  o.width = kSize;
  o.height = kSize;
  o.threads = 2;
  o.shading = Shading::Unlit;
  return renderEmbree(scene, view, o).image;
}

TEST(DofReference, LensSamplesFillTheUnitDiscEvenly) {
  glm::dvec2 mean(0.0);
  double r2 = 0.0;
  constexpr int n = 256;
  for (int i = 0; i < n; ++i) {
    const glm::vec2 p = lensSample(i);
    ASSERT_LE(glm::length(p), 1.0f + 1e-6f) << i;
    mean += glm::dvec2(p);
    r2 += double(glm::dot(p, p));
  }
  EXPECT_NEAR(mean.x / n, 0.0, 0.01);
  EXPECT_NEAR(mean.y / n, 0.0, 0.01);
  EXPECT_NEAR(r2 / n, 0.5, 0.01);  // E|p|^2 of a uniform unit disc
  // Each quadrant of the disc gets a quarter of every 64-sample prefix, give or take two.
  int quadrant[4] = {};
  for (int i = 0; i < 64; ++i) {
    const glm::vec2 p = lensSample(i);
    ++quadrant[(p.x < 0.0f) + 2 * (p.y < 0.0f)];
  }
  for (int q : quadrant) EXPECT_NEAR(q, 16, 2);
}

TEST(DofReference, InFocusTransparentPlaneIsThePinholeImage) {
  // A half-transparent checkerboard on the focus plane over a wall of one colour far out of
  // focus: every lens sample sees the same composite, so the mean is the pinhole frame.
  Scene s;
  s.background = glm::vec4(0.0f);
  addChecker(s, 1.0f, 0.5f);
  addQuad(s, {-40.0f, -40.0f}, {40.0f, 40.0f}, 4.0f, glm::vec4(0.3f, 0.8f, 0.3f, 1.0f));
  const View view = lensView();
  const ThinLens lens = lensFor(6.0f, 4.0f);
  ASSERT_NEAR(lens.cocRadius(4.0f), 6.0f, 1e-4f);
  DofReferenceStats stats;
  const Image out = renderDofReference(s, view, lens, options(16), &stats);
  const Image want = pinhole(s, view);
  EXPECT_EQ(stats.samples, 16);
  EXPECT_EQ(stats.hits, 16u * 2u * kSize * kSize);  // two hits every ray
  for (size_t p = 0; p < want.pixels.size(); ++p)
    for (int c = 0; c < 4; ++c) ASSERT_NEAR(out.pixels[p][c], want.pixels[p][c], 1e-6f) << p;
}

TEST(DofReference, OutOfFocusPlaneIsNotThePinholeImage) {
  // The same checkerboard off the focus plane blurs: the test above is not passing by accident.
  Scene s;
  s.background = glm::vec4(0.0f);
  addChecker(s, 3.0f, 1.0f);
  const View view = lensView();
  const Image out = renderDofReference(s, view, lensFor(4.0f, 3.0f), options(16));
  const Image want = pinhole(s, view);
  float largest = 0.0f;
  for (size_t p = 0; p < want.pixels.size(); ++p)
    largest = std::max(largest, std::abs(out.pixels[p].r - want.pixels[p].r));
  EXPECT_GT(largest, 0.2f);
}

// A white square 1.5 pixels wide at depth u, centred on the image centre (24, 24): each lens
// sample lights its 1 to 4 pixels, moved by up to the CoC radius.
void expectDiscOfRadius(float radius, float u) {
  Scene s;
  s.background = glm::vec4(0.0f);
  const float half = 0.75f * 2.0f * u / float(kSize);
  addQuad(s, {-half, -half}, {half, half}, u, glm::vec4(1.0f));
  const ThinLens lens = lensFor(radius, u);
  ASSERT_NEAR(std::abs(lens.cocRadius(u)), radius, 1e-4f);
  const Image out = renderDofReference(s, lensView(), lens, options(256));
  float farthest = 0.0f, total = 0.0f, inner = 0.0f, ring = 0.0f;
  int innerCount = 0, ringCount = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const glm::vec4 p = out.at(x, y);
      const float d = std::hypot(float(x) + 0.5f - 24.0f, float(y) + 0.5f - 24.0f);
      EXPECT_NEAR(p.r, p.a, 1e-6f);  // white, premultiplied
      total += p.a;
      if (p.a > 0.0f) farthest = std::max(farthest, d);
      if (d < 0.5f * radius) inner += p.a, ++innerCount;
      if (d > 0.5f * radius && d < radius - 1.5f) ring += p.a, ++ringCount;
    }
  // The square's own half-width (0.75, 1.06 along a diagonal) on top of the disc's radius.
  EXPECT_GT(farthest, radius - 1.0f);
  EXPECT_LE(farthest, radius + 1.07f);
  EXPECT_NEAR(total, 2.25f, 0.25f);  // the square's light, 2.25 pixels of white, spread out
  // Flat (a disc, not a bell): the inner half and the ring around it equally bright.
  EXPECT_NEAR(inner / float(innerCount), ring / float(ringCount), 0.15f * ring / float(ringCount));
}

TEST(DofReference, BrightPointBehindFocusBecomesADiscOfItsCoc) {
  expectDiscOfRadius(8.0f, 3.0f);
}
TEST(DofReference, BrightPointInFrontOfFocusBecomesADiscOfItsCoc) {
  expectDiscOfRadius(6.0f, 0.5f);
}

TEST(DofReference, ConstantWallKeepsItsColourToTheEdges) {
  Scene s;
  s.background = glm::vec4(0.0f);
  const glm::vec4 colour(0.25f, 0.63f, 0.75f, 1.0f);
  addQuad(s, {-40.0f, -40.0f}, {40.0f, 40.0f}, 2.0f, colour);
  const Image out = renderDofReference(s, lensView(), lensFor(11.0f, 2.0f), options(32));
  const glm::vec4 want = pinhole(s, lensView()).pixels[0];
  EXPECT_GT(want.r, 0.0f);
  for (const glm::vec4& p : out.pixels)
    for (int c = 0; c < 4; ++c) ASSERT_NEAR(p[c], want[c], 1e-6f);
}

TEST(DofReference, ConvergesAsTheSamplesDouble) {
  Scene s;
  s.background = glm::vec4(0.0f);
  addChecker(s, 3.0f, 1.0f);
  DofReferenceStats stats;
  renderDofReference(s, lensView(), lensFor(6.0f, 3.0f), options(64), &stats);
  ASSERT_EQ(stats.convergence.size(), 6u);  // 2, 4, 8, 16, 32, 64
  for (size_t i = 0; i < stats.convergence.size(); ++i)
    EXPECT_EQ(stats.convergence[i].samples, 2 << i);
  const auto rmse = [&](size_t i) { return stats.convergence[i].rmse; };
  EXPECT_GT(rmse(0), 0.02);  // the blur is real
  EXPECT_LT(rmse(5), 0.5 * rmse(2));
  EXPECT_LT(rmse(2), rmse(0));
  // A count that is no power of two ends with N against floor(N / 2).
  renderDofReference(s, lensView(), lensFor(6.0f, 3.0f), options(12), &stats);
  ASSERT_EQ(stats.convergence.size(), 4u);  // 2, 4, 8, then 12 against 6
  EXPECT_EQ(stats.convergence.back().samples, 12);
}

TEST(DofReference, RefusesBadInput) {
  Scene s;
  addQuad(s, {-1.0f, -1.0f}, {1.0f, 1.0f}, 2.0f, glm::vec4(1.0f));
  EXPECT_THROW(renderDofReference(s, lensView(), lensFor(2.0f, 2.0f), options(0)), Error);
  View ortho = lensView();
  ortho.camera.projection = Projection::Orthographic;
  EXPECT_THROW(renderDofReference(s, ortho, lensFor(2.0f, 2.0f), options(4)), Error);
}

}  // namespace
}  // namespace deepimage
