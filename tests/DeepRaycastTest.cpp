// Raycasting deep images (thesis 7.5) built in the test: from the capture's own camera the
// interpolated surfaces give back the fragments' colours, an orbited view of a plane of smoothly
// varying colour matches the plane itself, transparency composites in depth order, and space
// leaping changes nothing but the time.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "deepimage/Composite.h"
#include "sampling/DeepRaycast.h"

namespace deepimage::sampling {
namespace {

constexpr int kSize = 48;

// The capture: orthographic, looking down -z from z = 10 at the origin, 4 units tall.
Camera captureCamera() {
  Camera c;
  c.projection = Projection::Orthographic;
  c.eye = {0, 0, 10};
  c.target = {0, 0, 0};
  c.orthoHeight = 4.0f;
  return c;
}

glm::vec4 gradient(glm::vec2 pixel) {  // smooth colour over the capture's image
  return {0.1f + 0.8f * pixel.x / kSize, 0.2f + 0.6f * pixel.y / kSize, 0.5f, 1.0f};
}

struct PlaneDeep {
  DeepImage image;
  std::vector<FragmentGeometry> geometry;
  CaptureCamera camera;
  glm::mat4 worldToCapture;

  // Planes z = zWorld[i] + slope x (facing the camera), each in every pixel, colour from
  // colourOf.
  PlaneDeep(std::vector<float> zWorld, const std::function<glm::vec4(int, int, int)>& colourOf,
            float slope = 0.0f) {
    const Camera cam = captureCamera();
    camera = CaptureCamera::from(cam, kSize, kSize);
    worldToCapture = cam.viewMatrix();
    std::vector<uint64_t> offsets{0};
    std::vector<Fragment> frags;
    std::sort(zWorld.begin(), zWorld.end(), std::greater<>());  // nearest first
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        const float xWorld = camera.pixelCentre(x, y, 1.0f).x;
        for (size_t i = 0; i < zWorld.size(); ++i) {
          frags.push_back(
              {packSrgb8Alpha8(colourOf(x, y, int(i))), 10.0f - zWorld[i] - slope * xWorld});
          geometry.push_back({encodeOctahedral(glm::normalize(glm::vec3(-slope, 0, 1)))});
        }
        offsets.push_back(frags.size());
      }
    image = DeepImage(kSize, kSize, std::move(offsets), std::move(frags));
  }
  GeometricDeepImage view() const { return {image, geometry, camera}; }
};

TEST(DeepRaycast, TheCaptureCameraGivesBackTheFragments) {
  PlaneDeep d({0.0f, 0.7f}, [](int x, int y, int i) {
    glm::vec4 c = gradient({x, y});
    c.a = i == 0 ? 0.5f : 1.0f;
    return c;
  });
  for (bool leap : {true, false}) {
    RaycastOptions o;
    o.spaceLeaping = leap;
    RaycastStats stats;
    const Image img =
        raycastDeepImage(d.view(), d.worldToCapture, captureCamera(), kSize, kSize, o, &stats);
    EXPECT_EQ(stats.lonelyFragments, 0u);
    EXPECT_EQ(stats.lostPixelShare(), 0.0);
    // Every ray through an interior pixel centre meets both planes at that pixel's fragments.
    for (int y = 1; y < kSize - 1; ++y)
      for (int x = 1; x < kSize - 1; ++x) {
        const glm::vec4 want =
            compositeOver(d.image.pixel(size_t(y) * kSize + size_t(x)), glm::vec4(0.0f));
        const glm::vec4 got = img.at(x, y);
        for (int c = 0; c < 4; ++c) ASSERT_NEAR(got[c], want[c], 1e-5f) << x << "," << y;
      }
  }
}

// A transparent square over an opaque plane, the square in pixels 10 to 29 only. Its first
// and last columns and rows are corners of primitives on one side only (the tiles on the other
// hold pairs), so a ray walking the tile on one side of its wall lost them; and each inner
// fragment is the corner of four patches, which must count once.
TEST(DeepRaycast, TheCaptureCameraMeetsEveryCornerOnce) {
  // The square 8 units in front of the plane: too far to connect to it across its edges.
  const PlaneDeep planes({0.0f, 8.0f}, [](int x, int y, int i) {
    return i == 0 ? glm::vec4(0.9f, 0.1f, 0.2f, 0.5f) : gradient({x, y});
  });
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> frags;
  std::vector<FragmentGeometry> geometry;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const size_t p = size_t(y) * kSize + size_t(x);
      for (uint64_t f = planes.image.offsets()[p]; f < planes.image.offsets()[p + 1]; ++f) {
        const bool square = x >= 10 && x < 30 && y >= 10 && y < 30;
        if (f == planes.image.offsets()[p] && !square) continue;
        frags.push_back(planes.image.fragments()[f]);
        geometry.push_back(planes.geometry[f]);
      }
      offsets.push_back(frags.size());
    }
  const DeepImage image(kSize, kSize, std::move(offsets), std::move(frags));
  for (bool leap : {true, false}) {
    RaycastOptions o;
    o.spaceLeaping = leap;
    const DeepRaycaster raycaster({image, geometry, planes.camera}, o);
    EXPECT_EQ(raycaster.setupStats().lostPixels, 0u);
    const Image img = raycaster.render(planes.worldToCapture, captureCamera(), kSize, kSize);
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        const glm::vec4 want =
            compositeOver(image.pixel(size_t(y) * kSize + size_t(x)), glm::vec4(0.0f));
        const glm::vec4 got = img.at(x, y);
        for (int c = 0; c < 4; ++c)
          ASSERT_NEAR(got[c], want[c], 1e-5f) << x << "," << y << " leaping " << leap;
      }
  }
}

// The orbited view: 35 degrees about the y axis, perspective, looking at the plane z = 0.
Camera orbitCamera() {
  Camera c;
  c.projection = Projection::Perspective;
  const float a = glm::radians(35.0f);
  c.eye = {6.0f * std::sin(a), 1.0f, 6.0f * std::cos(a)};
  c.target = {0, 0, 0};
  c.fovYDegrees = 40.0f;
  return c;
}

TEST(DeepRaycast, ReportsTheShareOfCoveredPixelsLostToLonelyFragments) {
  // A plane in every pixel, and in two pixels a speck far in front of it that connects to
  // nothing: those two of the 48 x 48 covered pixels are not reproduced.
  const PlaneDeep plane({0.0f}, [](int x, int y, int) { return gradient({x, y}); });
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> frags;
  std::vector<FragmentGeometry> geometry;
  for (size_t p = 0; p < plane.image.pixelCount(); ++p) {
    if (p == 10 * kSize + 10 || p == 30 * kSize + 5) {
      frags.push_back({packSrgb8Alpha8({1, 0, 0, 1}), 3.0f});
      geometry.push_back({encodeOctahedral({0, 0, 1})});
    }
    frags.push_back(plane.image.fragments()[p]);
    geometry.push_back(plane.geometry[p]);
    offsets.push_back(frags.size());
  }
  const DeepImage image(kSize, kSize, std::move(offsets), std::move(frags));
  const DeepRaycaster raycaster({image, geometry, plane.camera}, {});
  const RaycastStats& stats = raycaster.setupStats();
  EXPECT_EQ(stats.lonelyFragments, 2u);
  EXPECT_EQ(stats.coveredPixels, uint64_t(kSize * kSize));
  EXPECT_EQ(stats.lostPixels, 2u);
  EXPECT_DOUBLE_EQ(stats.lostPixelShare(), 2.0 / double(kSize * kSize));
  // The plane alone loses nothing.
  const DeepRaycaster whole(plane.view(), {});
  EXPECT_EQ(whole.setupStats().lostPixels, 0u);
  EXPECT_EQ(whole.setupStats().lostPixelShare(), 0.0);
}

TEST(DeepRaycast, AnOrbitedPlaneMatchesItsDirectRender) {
  PlaneDeep d({0.0f}, [](int x, int y, int) { return gradient({x, y}); });
  const int w = 64, h = 48;
  const Camera view = orbitCamera();
  for (bool leap : {true, false}) {
    RaycastOptions o;
    o.spaceLeaping = leap;
    const Image img = raycastDeepImage(d.view(), d.worldToCapture, view, w, h, o);
    int compared = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        // The direct render: the plane z = 0 where the ray meets it, its colour the gradient at
        // that point of the capture's image (pixel centres at +0.5).
        const Ray r = viewRay(view, w, h, float(x) + 0.5f, float(y) + 0.5f, glm::mat4(1.0f));
        const float t = -r.origin.z / r.direction.z;
        const glm::vec3 p = r.origin + t * r.direction;
        const glm::vec2 pixel((p.x / 2.0f + 1.0f) * 0.5f * kSize,
                              (1.0f - p.y / 2.0f) * 0.5f * kSize);
        // Away from the edges: at least a pixel inside the pixel centres' square.
        if (pixel.x < 1.5f || pixel.y < 1.5f || pixel.x > kSize - 1.5f || pixel.y > kSize - 1.5f) {
          continue;
        }
        const glm::vec4 want = gradient(pixel - 0.5f);
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(img.at(x, y)[c], want[c], 2.0f / 255.0f) << x << "," << y;
        EXPECT_NEAR(img.at(x, y).a, 1.0f, 1e-5f);
        ++compared;
      }
    EXPECT_GT(compared, w * h / 4);
  }
}

TEST(DeepRaycast, SpaceLeapingChangesNothingButTheWalk) {
  // Three planes far apart in depth (about 25 pixels between neighbours): empty cells between.
  PlaneDeep d({2.0f, 0.0f, -2.2f}, [](int x, int y, int i) {
    glm::vec4 c = gradient({x, y});
    c.a = 0.3f + 0.2f * float(i);
    return c;
  });
  RaycastOptions with, without;
  with.leapCellPixels = 4;
  without.spaceLeaping = false;
  RaycastStats a, b;
  const Image ia = raycastDeepImage(d.view(), d.worldToCapture, orbitCamera(), 40, 30, with, &a);
  const Image ib = raycastDeepImage(d.view(), d.worldToCapture, orbitCamera(), 40, 30, without, &b);
  EXPECT_GT(a.leaps, 0u);
  EXPECT_EQ(b.leaps, 0u);
  EXPECT_LT(a.tilesVisited, b.tilesVisited);
  for (size_t i = 0; i < ia.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) ASSERT_NEAR(ia.pixels[i][c], ib.pixels[i][c], 1e-6f) << i;
}

TEST(DeepRaycast, QuadsLeaveHolesWhereSurfacesAreSteep) {
  // A plane at 56 degrees to the capture: its projection-aligned quads are stairs without
  // risers, which a view from the side the risers face sees through; the patches are whole.
  PlaneDeep d(
      {0.0f},
      [](int x, int y, int) {
        return gradient({x, y});
      },
      -1.5f);
  RaycastOptions quads;
  quads.quadsOnly = true;
  const Image q = raycastDeepImage(d.view(), d.worldToCapture, orbitCamera(), 64, 48, quads);
  const Image p = raycastDeepImage(d.view(), d.worldToCapture, orbitCamera(), 64, 48, {});
  int covered = 0, holes = 0;
  for (size_t i = 0; i < p.pixels.size(); ++i) {
    if (p.pixels[i].a < 0.5f) continue;
    ++covered;
    holes += q.pixels[i].a < 0.5f;
  }
  EXPECT_GT(covered, 100);
  EXPECT_GT(holes, covered / 10) << holes << " of " << covered;
}

}  // namespace
}  // namespace deepimage::sampling
