// Deep image mipmapping (thesis 7.6): deep images built in the test, with known answers. An
// opaque single-depth scene's 2D levels composite to the regular mipmap; planes keep one
// fragment per pixel at the right depth; levels stay sorted within their fragment budget; the
// 1x1 level keeps the scene's surfaces; the thread count changes nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "TestScenes.h"
#include "deepimage/Composite.h"
#include "deepimage/Error.h"
#include "mipmap/DeepMipmap.h"
#include "mipmap/MipmapCapture.h"
#include "mipmap/RegularMipmap.h"
#include "util/ImageCompare.h"

namespace {

using namespace deepimage;
using namespace deepimage::mipmap;
using namespace deepimage::sampling;

struct DeepFragment {
  Fragment fragment;
  glm::vec3 normal;
};

// An orthographic capture two units tall, its pixels' lists made by `pixel`, sorted.
struct TestDeep {
  DeepImage image;
  std::vector<FragmentGeometry> geometry;
  CaptureCamera camera;

  TestDeep(int size, const std::function<std::vector<DeepFragment>(int, int)>& pixel) {
    camera.projection = Projection::Orthographic;
    camera.width = camera.height = size;
    camera.orthoHeight = 2.0f;
    std::vector<uint64_t> offsets{0};
    std::vector<Fragment> frags;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        std::vector<DeepFragment> list = pixel(x, y);
        std::sort(list.begin(), list.end(), [](const DeepFragment& a, const DeepFragment& b) {
          return a.fragment.key() < b.fragment.key();
        });
        for (const DeepFragment& f : list) {
          frags.push_back(f.fragment);
          geometry.push_back({encodeOctahedral(f.normal)});
        }
        offsets.push_back(frags.size());
      }
    image = DeepImage(size, size, std::move(offsets), std::move(frags));
  }
  GeometricDeepImage view() const { return {image, geometry, camera}; }
};

MipmapOptions optionsFor(SamplingMode mode, int threads = 0) {
  MipmapOptions o;
  o.mode = mode;
  o.threads = threads;
  return o;
}

glm::vec4 randomOpaque(test::TestRandom& r) {
  return {r.uniform(0, 1), r.uniform(0, 1), r.uniform(0, 1), 1.0f};
}

// One depth, opaque, random colours, holes that line up with no tile at any level, and facets
// whose normals alternate in 3-pixel stripes so sharply that no group spans two facets: the
// groups of a tile then meet in one pixel at one depth and merge by eq 7.7 and 7.8.
TestDeep flatOpaqueScene(int size) {
  test::TestRandom r(7);
  std::vector<glm::vec4> colours(size_t(size) * size_t(size));
  for (glm::vec4& c : colours) c = randomOpaque(r);
  return TestDeep(size, [&, size](int x, int y) -> std::vector<DeepFragment> {
    const float dx = float(x) - 0.37f * float(size), dy = float(y) - 0.61f * float(size);
    if (dx * dx + dy * dy < 0.04f * float(size * size) || (x * 7 + y * 3) % 13 == 0) return {};
    const glm::vec3 n =
        (x / 3) % 2 ? glm::vec3(0.9f, 0.0f, 0.436f) : glm::vec3(-0.9f, 0.0f, 0.436f);
    return {{{packSrgb8Alpha8(colours[size_t(y) * size_t(size) + size_t(x)]), 5.0f},
             glm::normalize(n)}};
  });
}

// Many layers at random depths with random colour, alpha and normals.
TestDeep randomDeepScene(int size, int maxLayers, uint64_t seed) {
  test::TestRandom r(seed);
  return TestDeep(size, [&, maxLayers](int, int) {
    std::vector<DeepFragment> list;
    const int n = int(r.uniform(0.0f, float(maxLayers) + 0.999f));
    for (int i = 0; i < n; ++i) {
      const glm::vec4 c(r.uniform(0, 1), r.uniform(0, 1), r.uniform(0, 1), r.uniform(0.05f, 1));
      const glm::vec3 normal(r.uniform(-1, 1), r.uniform(-1, 1), r.uniform(0.1f, 1));
      list.push_back({{packSrgb8Alpha8(c), r.uniform(2.0f, 12.0f)}, glm::normalize(normal)});
    }
    return list;
  });
}

// The largest channel difference of two images as 8-bit sRGB PNGs over black would show them.
float maxSrgbDifference(const Image& a, const Image& b) {
  const Image sa = encodeSrgbForCompare(a), sb = encodeSrgbForCompare(b);
  float worst = 0.0f;
  for (size_t i = 0; i < sa.pixels.size(); ++i)
    for (int k = 0; k < 4; ++k)
      worst = std::max(worst, std::abs(sa.pixels[i][k] - sb.pixels[i][k]));
  return worst;
}

TEST(DeepMipmap, OpaqueFlatSceneComposites2DLevelsToTheRegularMipmap) {
  const TestDeep d = flatOpaqueScene(64);
  const DeepMipmap mip = buildDeepMipmap(d.view(), optionsFor(SamplingMode::TwoD));
  const std::vector<Image> regular = regularMipmap(compositeSorted(d.image));
  ASSERT_EQ(mip.topLevel(), 6);
  ASSERT_EQ(regular.size(), 6u);
  for (int level = 1; level <= mip.topLevel(); ++level) {
    const DeepImage& image = mip.level(level).image;
    ASSERT_EQ(image.width(), 64 >> level);
    // One depth: every pixel ends with one fragment at most (eq 7.7 merges the facets).
    for (size_t p = 0; p < image.pixelCount(); ++p) ASSERT_LE(image.count(p), 1u) << level;
    // Within rounding: the same 8-bit sRGB codes as PNGs (measured: every code equal), one
    // code allowed for a float rounding that lands the other side of a code's boundary.
    EXPECT_LE(maxSrgbDifference(compositeSorted(image), regular[size_t(level - 1)]),
              1.0f / 255 + 1e-6f)
        << "level " << level;
  }
}

TEST(DeepMipmap, CoverageScalesAlphaIn2DSampling) {
  // Without alpha scaled by coverage, a tile half covered would composite to its full colour.
  const TestDeep d(4, [](int x, int) -> std::vector<DeepFragment> {
    if (x % 2) return {};
    return {{{packSrgb8Alpha8({1.0f, 1.0f, 1.0f, 1.0f}), 3.0f}, {0, 0, 1}}};
  });
  const DeepMipmap mip = buildDeepMipmap(d.view(), optionsFor(SamplingMode::TwoD));
  const MipmapLevel& l1 = mip.level(1);
  for (size_t p = 0; p < 4; ++p) {
    ASSERT_EQ(l1.image.count(p), 1u);
    EXPECT_FLOAT_EQ(l1.colour[l1.image.offsets()[p]].a, 0.5f);
    EXPECT_EQ(l1.weight[l1.image.offsets()[p]], 2u);
  }
}

void expectPlaneAtEveryLevel(SamplingMode mode, float slope) {
  // z_eye = -(6 + slope * x_eye): a plane facing the camera (slope 0) or tilted about y.
  const float depth0 = 6.0f;
  const glm::vec3 normal = glm::normalize(glm::vec3(slope, 0.0f, 1.0f));
  CaptureCamera cam;
  cam.projection = Projection::Orthographic;
  cam.width = cam.height = 64;
  const TestDeep d(64, [&](int x, int y) -> std::vector<DeepFragment> {
    const float xe = cam.pixelCentre(x, y, 0.0f).x;
    return {{{packSrgb8Alpha8({0.2f, 0.5f, 0.8f, 0.6f}), depth0 + slope * xe}, normal}};
  });
  const DeepMipmap mip = buildDeepMipmap(d.view(), optionsFor(mode));
  ASSERT_EQ(mip.topLevel(), 6);
  for (int level = 1; level <= mip.topLevel(); ++level) {
    const MipmapLevel& l = mip.level(level);
    ASSERT_EQ(l.image.width(), 64 >> level);
    for (int y = 0; y < l.image.height(); ++y)
      for (int x = 0; x < l.image.width(); ++x) {
        const size_t p = size_t(y) * size_t(l.image.width()) + size_t(x);
        ASSERT_EQ(l.image.count(p), 1u) << "level " << level << " pixel " << x << "," << y;
        const uint64_t f = l.image.offsets()[p];
        // The plane's depth at the level's own pixel centre: its camera places it.
        const float expected = depth0 + slope * l.camera.pixelCentre(x, y, 0.0f).x;
        if (slope == 0.0f)
          ASSERT_EQ(l.image.fragments()[f].depth, depth0);
        else
          ASSERT_NEAR(l.image.fragments()[f].depth, expected, 1e-5f) << level;
        EXPECT_EQ(l.weight[f], 1u << (2 * level));
        EXPECT_GT(glm::dot(l.view().normal(f), normal), 0.9999f);
        EXPECT_NEAR(l.colour[f].a, 0.6f, 1e-5f);
      }
  }
}

TEST(DeepMipmap, ConstantPlaneKeepsOneFragmentPerPixelAtItsDepth2D) {
  expectPlaneAtEveryLevel(SamplingMode::TwoD, 0.0f);
}
TEST(DeepMipmap, ConstantPlaneKeepsOneFragmentPerPixelAtItsDepth3D) {
  expectPlaneAtEveryLevel(SamplingMode::ThreeD, 0.0f);
}
TEST(DeepMipmap, TiltedPlaneKeepsOneFragmentPerPixelOnThePlane) {
  expectPlaneAtEveryLevel(SamplingMode::TwoD, 0.7f);
  expectPlaneAtEveryLevel(SamplingMode::ThreeD, 0.7f);
}

void expectSortedWithin(const DeepMipmap& mip, int capacity, bool& sawFull) {
  for (const MipmapLevel& l : mip.levels) {
    ASSERT_EQ(l.geometry.size(), l.image.fragmentCount());
    ASSERT_EQ(l.colour.size(), l.image.fragmentCount());
    ASSERT_EQ(l.weight.size(), l.image.fragmentCount());
    for (size_t p = 0; p < l.image.pixelCount(); ++p) {
      const auto px = l.image.pixel(p);
      ASSERT_LE(px.size(), size_t(capacity)) << "level " << l.level;
      sawFull = sawFull || px.size() == size_t(capacity);
      for (size_t i = 1; i < px.size(); ++i)
        ASSERT_LT(px[i - 1].key(), px[i].key()) << "level " << l.level << " pixel " << p;
    }
  }
}

TEST(DeepMipmap, LevelsStaySortedWithinTheirFragmentBudget) {
  const TestDeep d = randomDeepScene(32, 40, 11);
  for (SamplingMode mode : {SamplingMode::TwoD, SamplingMode::ThreeD})
    for (int capacity : {16, 4}) {
      MipmapOptions o = optionsFor(mode);
      o.maxFragments = capacity;
      bool sawFull = false;
      expectSortedWithin(buildDeepMipmap(d.view(), o), capacity, sawFull);
      EXPECT_TRUE(sawFull) << "the scene never fills a pixel: the overflow is not tested";
    }
}

TEST(DeepMipmap, TwoDimensionalLevelsKeepEveryFragmentsWeight) {
  // In 2D every fragment joins a group (singles included) and merges sum weights: each level
  // stands for every input fragment. 3D drops single-fragment groups.
  const TestDeep d = randomDeepScene(32, 40, 5);
  const DeepMipmap mip2 = buildDeepMipmap(d.view(), optionsFor(SamplingMode::TwoD));
  const DeepMipmap mip3 = buildDeepMipmap(d.view(), optionsFor(SamplingMode::ThreeD));
  uint64_t previous3 = d.image.fragmentCount();
  for (int level = 1; level <= mip2.topLevel(); ++level) {
    const auto& w2 = mip2.level(level).weight;
    EXPECT_EQ(std::accumulate(w2.begin(), w2.end(), uint64_t(0)), d.image.fragmentCount());
    const auto& w3 = mip3.level(level).weight;
    const uint64_t total3 = std::accumulate(w3.begin(), w3.end(), uint64_t(0));
    EXPECT_LE(total3, previous3);
    previous3 = total3;
  }
  EXPECT_LT(previous3, d.image.fragmentCount());
}

TEST(DeepMipmap, ThreeDimensionalLevelsDropLoneFragments) {
  // Dots no neighbour connects to: 2D keeps them (alpha x 1/4), 3D drops them.
  const TestDeep d(8, [](int x, int y) -> std::vector<DeepFragment> {
    if (x % 2 || y % 2) return {};
    return {{{packSrgb8Alpha8({1, 0, 0, 1}), 4.0f}, {0, 0, 1}}};
  });
  const DeepMipmap mip2 = buildDeepMipmap(d.view(), optionsFor(SamplingMode::TwoD));
  const DeepMipmap mip3 = buildDeepMipmap(d.view(), optionsFor(SamplingMode::ThreeD));
  EXPECT_EQ(mip2.level(1).image.fragmentCount(), 16u);
  EXPECT_NEAR(mip2.level(1).colour[0].a, 0.25f, 1e-6f);
  EXPECT_EQ(mip3.level(1).image.fragmentCount(), 0u);
}

TEST(DeepMipmap, TopLevelHoldsTheScenesSurfaces) {
  // Three layers over the whole image (half transparent, colour varying) and a small opaque
  // square in front of a quarter of it.
  const float depths[3] = {4.0f, 8.0f, 12.0f};
  const TestDeep d(32, [&](int x, int y) {
    std::vector<DeepFragment> list;
    for (int k = 0; k < 3; ++k) {
      glm::vec4 c(0.1f, 0.1f, 0.1f, 0.5f);
      c[k] = 0.3f + 0.4f * float((x + y) % 2);
      list.push_back({{packSrgb8Alpha8(c), depths[k]}, {0, 0, 1}});
    }
    if (x < 16 && y < 16) list.push_back({{packSrgb8Alpha8({1, 1, 1, 1}), 1.0f}, {0, 0, 1}});
    return list;
  });
  for (SamplingMode mode : {SamplingMode::TwoD, SamplingMode::ThreeD}) {
    const DeepMipmap mip = buildDeepMipmap(d.view(), optionsFor(mode));
    const MipmapLevel& top = mip.level(mip.topLevel());
    ASSERT_EQ(top.image.width(), 1);
    uint64_t f = 0;
    if (mode == SamplingMode::TwoD) {
      // The square covers a quarter of the image, which its alpha now says.
      ASSERT_EQ(top.image.count(0), 4u);
      EXPECT_FLOAT_EQ(top.image.fragments()[0].depth, 1.0f);
      EXPECT_EQ(top.weight[0], 16u * 16u);
      EXPECT_NEAR(top.colour[0].a, 0.25f, 1e-5f);
      f = 1;
    } else {
      // At 2x2 the square is one pixel of its tile, a lone fragment: 3D drops it.
      ASSERT_EQ(top.image.count(0), 3u);
    }
    for (int k = 0; k < 3; ++k, ++f) {
      EXPECT_FLOAT_EQ(top.image.fragments()[f].depth, depths[k]);
      EXPECT_EQ(top.weight[f], 32u * 32u);
      EXPECT_NEAR(top.colour[f].a, 128.0f / 255, 1e-5f);  // 0.5 as the capture stores it
      // Straight colour: the layer's mean over the image, RGB decoded from the capture's codes.
      const float mean = 0.5f * (decodeSrgb8(encodeSrgb8(0.3f)) + decodeSrgb8(encodeSrgb8(0.7f)));
      EXPECT_NEAR(top.colour[f][k], mean, 1e-4f) << samplingModeName(mode) << " layer " << k;
      EXPECT_NEAR(top.colour[f][(k + 1) % 3], decodeSrgb8(encodeSrgb8(0.1f)), 1e-4f);
    }
  }
}

void expectSameLevels(const DeepMipmap& a, const DeepMipmap& b) {
  ASSERT_EQ(a.topLevel(), b.topLevel());
  for (int level = 1; level <= a.topLevel(); ++level) {
    const MipmapLevel& la = a.level(level);
    const MipmapLevel& lb = b.level(level);
    ASSERT_EQ(la.image.offsets(), lb.image.offsets()) << level;
    ASSERT_EQ(la.image.fragments(), lb.image.fragments()) << level;
    ASSERT_EQ(la.weight, lb.weight) << level;
    for (size_t i = 0; i < la.geometry.size(); ++i) {
      ASSERT_EQ(la.geometry[i].normal, lb.geometry[i].normal);
      ASSERT_EQ(la.colour[i], lb.colour[i]);
    }
  }
}

TEST(DeepMipmap, OneAndTwoThreadsBuildTheSameLevels) {
  const TestDeep d = randomDeepScene(48, 24, 3);
  for (SamplingMode mode : {SamplingMode::TwoD, SamplingMode::ThreeD})
    expectSameLevels(buildDeepMipmap(d.view(), optionsFor(mode, 1)),
                     buildDeepMipmap(d.view(), optionsFor(mode, 2)));
}

TEST(DeepMipmapMerge, TwoDimensionalMergeFollowsEquation7_8) {
  // Front covers slots 0 and 1, back 1, 2 and 3: slot 0 sees the front, 2 and 3 the back,
  // slot 1 the front over the back.
  MergeFragment front, back;
  front.colour = {0.5f, 0.0f, 0.0f, 0.5f};  // premultiplied
  front.mask = 0b0011;
  front.depth = 1.0f;
  front.weight = 1;
  back.colour = {0.0f, 0.8f, 0.0f, 1.0f};
  back.mask = 0b1110;
  back.depth = 3.0f;
  back.weight = 3;
  const MergeFragment c = mergePair(SamplingMode::TwoD, front, back, 0.125f);
  const glm::vec4 over = front.colour + 0.5f * back.colour;
  const glm::vec4 expected = (front.colour + over + 2.0f * back.colour) / 4.0f;
  for (int k = 0; k < 4; ++k) EXPECT_FLOAT_EQ(c.colour[k], expected[k]);
  EXPECT_EQ(c.mask, 0b1111);
  EXPECT_EQ(c.weight, 4u);
  EXPECT_FLOAT_EQ(c.depth, (1.0f * 1 + 3.0f * 3) / 4);
}

TEST(DeepMipmapMerge, ThreeDimensionalMergeWeightsByAreaAndKeepsTransmittance) {
  MergeFragment a, b;
  a.colour = {1, 0, 0, 0.5f};
  a.normal = {0, 0, 1};
  a.mask = 0b0001;
  a.weight = 1;
  b.colour = {0, 1, 0, 0.5f};
  b.normal = glm::normalize(glm::vec3(1, 0, 0.25f));  // grazing: four times the area
  b.mask = 0b0001;
  b.weight = 1;
  b.depth = 1.0f;
  const MergeFragment c = mergePair(SamplingMode::ThreeD, a, b, 0.125f);
  const float sb = 1.0f / b.normal.z;
  EXPECT_NEAR(c.colour.r, 1.0f / (1.0f + sb), 1e-5f);
  EXPECT_NEAR(c.colour.g, sb / (1.0f + sb), 1e-5f);
  EXPECT_FLOAT_EQ(c.colour.a, 0.75f);  // eq 7.12: 1 - 0.5 x 0.5
  // Side by side (two halves of one surface that the sweep split), nothing is seen through
  // both: the alpha stays.
  a.mask = 0b0011;
  b.mask = 0b1100;
  EXPECT_FLOAT_EQ(mergePair(SamplingMode::ThreeD, a, b, 0.125f).colour.a, 0.5f);
}

TEST(DeepMipmapMerge, TheTwoSidesOfAThinWallMergeIntoOneSheet) {
  // A bottle's outer glass faces the camera, its inner glass (a hair behind) faces away: the
  // sum of their normals points nowhere in particular (here sideways), which would then
  // connect the wall to surfaces far behind it.
  MergeFragment outer, inner;
  outer.normal = glm::normalize(glm::vec3(0.3f, 0.0f, 0.95f));
  inner.normal = -glm::normalize(glm::vec3(0.2f, 0.0f, 0.98f));
  outer.mask = inner.mask = 0b1111;
  outer.weight = inner.weight = 1;
  outer.colour = inner.colour = {0.5f, 0.5f, 0.5f, 0.3f};
  inner.depth = 0.01f;
  for (SamplingMode mode : {SamplingMode::TwoD, SamplingMode::ThreeD}) {
    const MergeFragment c = mergePair(mode, outer, inner, 0.125f);
    EXPECT_NEAR(glm::length(c.normal), 1.0f, 1e-5f);
    EXPECT_GT(glm::dot(c.normal, outer.normal), 0.99f);
  }
}

TEST(DeepMipmapMerge, OverflowMergesTheClosestLightPair) {
  PixelMergeRules rules;
  rules.capacity = 3;
  rules.mode = SamplingMode::ThreeD;
  PixelFragments px(rules);
  for (float d : {1.0f, 5.0f, 5.1f, 9.0f}) {
    MergeFragment f;
    f.depth = d;
    f.colour = {0.5f, 0.5f, 0.5f, 1.0f};
    f.mask = 0b1111;
    f.weight = 1;
    px.add(f);
  }
  ASSERT_EQ(px.size(), 3);
  EXPECT_FLOAT_EQ(px[0].depth, 1.0f);
  EXPECT_FLOAT_EQ(px[1].depth, 5.05f);
  EXPECT_EQ(px[1].weight, 2u);
  EXPECT_FLOAT_EQ(px[2].depth, 9.0f);
}

TEST(DeepMipmap, HalfCameraPlacesEachPixelAtItsTilesCentre) {
  for (Projection projection : {Projection::Orthographic, Projection::Perspective}) {
    CaptureCamera c;
    c.projection = projection;
    c.width = 64;
    c.height = 32;
    c.fovYDegrees = 50.0f;
    c.orthoHeight = 3.0f;
    const CaptureCamera h = halfCamera(c);
    ASSERT_EQ(h.width, 32);
    ASSERT_EQ(h.height, 16);
    for (int y = 0; y < h.height; y += 5)
      for (int x = 0; x < h.width; x += 7) {
        glm::vec3 mean(0.0f);
        for (int k = 0; k < 4; ++k)
          mean += 0.25f * c.pixelCentre(2 * x + k % 2, 2 * y + k / 2, 7.0f);
        const glm::vec3 p = h.pixelCentre(x, y, 7.0f);
        for (int a = 0; a < 3; ++a) ASSERT_NEAR(p[a], mean[a], 1e-5f);
      }
    EXPECT_NEAR(h.pixelSize(7.0f), 2.0f * c.pixelSize(7.0f), 1e-6f);
  }
}

TEST(DeepMipmap, OddSizesReachOneByOne) {
  const TestDeep square = randomDeepScene(5, 3, 2);  // 5 -> 3 -> 2 -> 1
  const DeepMipmap mip = buildDeepMipmap(square.view(), optionsFor(SamplingMode::TwoD));
  ASSERT_EQ(mip.topLevel(), 3);
  EXPECT_EQ(mip.level(1).image.width(), 3);
  EXPECT_EQ(mip.level(2).image.width(), 2);
  EXPECT_EQ(mip.level(3).image.width(), 1);
  const auto& w = mip.level(3).weight;
  EXPECT_EQ(std::accumulate(w.begin(), w.end(), uint64_t(0)), square.image.fragmentCount());
}

// The thesis's tori, a 128x128 geometry capture (normals beside the fragments): the composited
// 2D levels stay close to the regular mipmap (thesis Fig 7.20 stays under 0.06), much closer
// than discarding pixels gets (a quarter of its distance at most).
TEST(DeepMipmap, RasterisedToriStayCloseToTheRegularMipmap) {
  std::string missing;
  const std::optional<Scene> scene = test::sceneIfDataPresent("tori", missing);
  ASSERT_TRUE(scene) << missing;
  const sampling::GeometricCapture c =
      captureForMipmap(*scene, orthographicFraming(*scene), 128, 128);
  ASSERT_GT(c.image.fragmentCount(), 10000u);
  const DeepMipmap mip = buildDeepMipmap(c.deep(), optionsFor(SamplingMode::TwoD));
  const std::vector<Image> regular = regularMipmap(compositeSorted(c.image));
  for (int level = 1; level <= 3; ++level) {
    const Image deep = compositeSorted(mip.level(level).image);
    const double fuzz = util::compareImages(encodeSrgbForCompare(deep),
                                            encodeSrgbForCompare(regular[size_t(level - 1)]))
                            .fuzz;
    EXPECT_LT(fuzz, 0.02) << "level " << level;  // measured 0.005, 0.007, 0.012
    // Every other pixel: what discarding gives at this level.
    Image discard(deep.width, deep.height);
    const Image full = compositeSorted(c.image);
    for (int y = 0; y < deep.height; ++y)
      for (int x = 0; x < deep.width; ++x) discard.at(x, y) = full.at(x << level, y << level);
    const double discardFuzz = util::compareImages(encodeSrgbForCompare(discard),
                                                   encodeSrgbForCompare(regular[size_t(level - 1)]))
                                   .fuzz;
    EXPECT_LT(4.0 * fuzz, discardFuzz) << "level " << level;  // measured 0.032, 0.057, 0.093
  }
}

TEST(DeepMipmap, RejectsBadOptionsAndMismatchedInput) {
  const TestDeep d = randomDeepScene(4, 2, 1);
  MipmapOptions o;
  o.maxFragments = 17;
  EXPECT_THROW(buildDeepMipmap(d.view(), o), Error);
  EXPECT_THROW(parseSamplingMode("4d"), Error);
  CaptureCamera wrong = d.camera;
  wrong.width = 8;
  EXPECT_THROW(buildDeepMipmap(GeometricDeepImage{d.image, d.geometry, wrong}, {}), Error);
  EXPECT_THROW(buildDeepMipmap(GeometricDeepImage{d.image, {}, d.camera}, {}), Error);
}

}  // namespace
