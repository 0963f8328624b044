// Fragment connectivity (thesis 7.4): the connect functions on the configurations of Fig 7.9,
// and the 2x2 sweep on deep images built here: a slanted plane, parallel planes, a sphere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "deepimage/Error.h"
#include "sampling/Connect.h"
#include "sampling/TileSweep.h"

namespace deepimage::sampling {
namespace {

constexpr float kPi = 3.14159265f;

// The ends below are one eye unit (one pixel) apart; the default length unit is 256 pixels.
constexpr float kUnit = 256.0f;

ConnectEnd end(glm::vec3 p, glm::vec3 n) {
  return {p, glm::normalize(n)};
}

float value(ConnectMethod m, const ConnectEnd& f, const ConnectEnd& g) {
  return connectValue(m, 0.3f, f, g, kUnit);
}

// Fig 7.9, in the xz plane (the camera looks down -z, F at the origin, G one pixel to the right).
struct Fig79 {
  ConnectEnd f, g;
};
std::map<char, Fig79> fig79() {
  const float t = 20.0f * kPi / 180.0f;
  return {
      // (a) coplanar, normals perpendicular to the line between them.
      {'a', {end({0, 0, 0}, {0, 0, 1}), end({1, 0, 0}, {0, 0, 1})}},
      // (b) a smooth bend: normals tilted apart symmetrically.
      {'b',
       {end({0, 0, 0}, {-std::sin(t), 0, std::cos(t)}),
        end({1, 0, 0}, {std::sin(t), 0, std::cos(t)})}},
      // (c) a crease: one normal turned 45 degrees.
      {'c', {end({0, 0, 0}, {0, 0, 1}), end({1, 0, 0}, {1, 0, 1})}},
      // (d) a step: parallel normals, G two pixels deeper; joining needs three flat pieces.
      {'d', {end({0, 0, 0}, {0, 0, 1}), end({1, 0, -2}, {0, 0, 1})}},
      // (e) a twist about the line between them: normals 120 degrees apart around L.
      {'e',
       {end({0, 0, 0}, {0, 0, 1}),
        end({1, 0, 0}, {0, std::sin(2 * kPi / 3), std::cos(2 * kPi / 3)})}},
  };
}

TEST(ConnectFunctions, HalfVectorRanksTheFig79Cases) {
  auto cases = fig79();
  std::map<char, float> v;
  for (auto& [name, c] : cases) {
    v[name] = value(ConnectMethod::HalfVector, c.f, c.g);
    // Symmetric in F and G.
    EXPECT_NEAR(v[name], value(ConnectMethod::HalfVector, c.g, c.f), 1e-6f) << name;
  }
  const float c = connectParamsFor(ConnectMethod::HalfVector).c;
  EXPECT_NEAR(v['a'], 0.0f, 1e-6f);  // the best case
  EXPECT_LT(v['a'], v['b']);
  EXPECT_LT(v['b'], c);  // simple surfaces connect
  EXPECT_LT(v['c'], c);
  EXPECT_GT(v['d'], c);  // the step and the twist do not
  EXPECT_GT(v['e'], c);
}

TEST(ConnectFunctions, TheAlternativesFailWhereTheThesisSaysTheyDo) {
  auto cases = fig79();
  // "Comparing the angle between fragment normals ... fails in (d)": (d) scores like (a).
  EXPECT_NEAR(value(ConnectMethod::Normal, cases['d'].f, cases['d'].g), 0.0f, 1e-6f);
  EXPECT_GT(value(ConnectMethod::HalfVector, cases['d'].f, cases['d'].g), 0.2f);
  // "Comparing the angle between the connecting line and each normal improves (d) but fails
  // for rotation about the line as in (e)": Frey et al.'s line-normal terms.
  // (its terms see the step: 2 pixels in units of 256, where the normal difference sees 0)
  EXPECT_NEAR(value(ConnectMethod::Frey13, cases['d'].f, cases['d'].g), 2.0f / kUnit, 1e-6f);
  EXPECT_NEAR(value(ConnectMethod::Frey13, cases['e'].f, cases['e'].g), 0.0f, 1e-6f);
  EXPECT_NEAR(value(ConnectMethod::Mark97, cases['e'].f, cases['e'].g), 0.0f, 1e-6f);
  // Depth alone sees only |L_z|: the step is a fraction of a unit and connects.
  EXPECT_LT(value(ConnectMethod::Depth, cases['d'].f, cases['d'].g), 0.1f);
  // Every function gives the coplanar case (a) zero.
  for (ConnectMethod m : allConnectMethods())
    EXPECT_NEAR(value(m, cases['a'].f, cases['a'].g), 0.0f, 1e-6f) << connectMethodName(m);
}

TEST(ConnectFunctions, MarkAndFreyAreZeroOnASlantedPlane) {
  const glm::vec3 n = glm::normalize(glm::vec3(0.4f, -0.3f, 1.0f));
  // G on F's tangent plane: n . (G - F) = 0.
  const glm::vec3 lxy(1.0f, 1.0f, 0.0f);
  const glm::vec3 g(lxy.x, lxy.y, -(n.x * lxy.x + n.y * lxy.y) / n.z);
  for (ConnectMethod m : {ConnectMethod::Mark97, ConnectMethod::Frey13})
    EXPECT_NEAR(value(m, end({0, 0, 0}, n), end(g, n)), 0.0f, 1e-6f) << connectMethodName(m);
  // The half vector keeps the depth term (eq 7.4), small here: its angular term is zero.
  EXPECT_NEAR(value(ConnectMethod::HalfVector, end({0, 0, 0}, n), end(g, n)),
              0.7f * std::abs(g.z) / kUnit, 1e-6f);
}

TEST(ConnectFunctions, NamesRoundTripAndUnknownNamesAreRefused) {
  for (ConnectMethod m : allConnectMethods())
    EXPECT_EQ(parseConnectMethod(connectMethodName(m)), m);
  EXPECT_THROW(parseConnectMethod("nearest"), Error);
}

TEST(FragmentGeometry, OctahedralNormalsRoundTrip) {
  for (glm::vec3 n : {glm::vec3(0, 0, 1), glm::vec3(0, 0, -1), glm::vec3(1, 0, 0),
                      glm::vec3(0.3f, -0.8f, 0.2f), glm::vec3(-0.5f, -0.5f, -0.7f)}) {
    n = glm::normalize(n);
    EXPECT_GT(glm::dot(decodeOctahedral(encodeOctahedral(n)), n), 0.99999f);
  }
}

// ---- Deep images built in the test ----

struct Sample {
  float depth;
  glm::vec3 normal;
};

// An orthographic capture of w x h pixels, one eye unit per pixel, with each pixel's samples.
struct TestDeep {
  DeepImage image;
  std::vector<FragmentGeometry> geometry;
  CaptureCamera camera;

  TestDeep(int w, int h, const std::function<std::vector<Sample>(int, int)>& samples) {
    std::vector<uint64_t> offsets{0};
    std::vector<Fragment> frags;
    std::vector<std::pair<uint64_t, uint32_t>> keyed;  // sorted below with the geometry
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        std::vector<Sample> s = samples(x, y);
        std::sort(s.begin(), s.end(), [](auto& a, auto& b) { return a.depth < b.depth; });
        for (const Sample& v : s) {
          frags.push_back({0xff808080u, v.depth});
          geometry.push_back({encodeOctahedral(v.normal)});
        }
        offsets.push_back(frags.size());
      }
    image = DeepImage(w, h, std::move(offsets), std::move(frags));
    camera.projection = Projection::Orthographic;
    camera.width = w;
    camera.height = h;
    camera.orthoHeight = float(h);  // one eye unit per pixel
  }
  GeometricDeepImage view() const { return {image, geometry, camera}; }
};

std::vector<FragmentGroup> groupsOfTile(const Connectivity& c, size_t t) {
  return {c.groups.begin() + long(c.tileOffsets[t]), c.groups.begin() + long(c.tileOffsets[t + 1])};
}

TEST(TileSweep, ASlantedPlaneIsOneGroupPerTile) {
  // z = -(10 + 0.8 x + 0.5 y): a steep plane (about 43 degrees), its normal facing the camera.
  const glm::vec3 n = glm::normalize(glm::vec3(0.8f, -0.5f, 1.0f));
  TestDeep d(8, 6, [&](int x, int y) {
    const float depth = 10.0f + 0.8f * float(x) - 0.5f * float(y);
    return std::vector<Sample>{{depth, n}};
  });
  for (TileMode mode : {TileMode::Separate, TileMode::Overlapping}) {
    const Connectivity c = connectTiles(d.view(), mode, {});
    ASSERT_EQ(c.tileCount(), mode == TileMode::Separate ? 12u : 35u);
    for (size_t t = 0; t < c.tileCount(); ++t) {
      const auto g = groupsOfTile(c, t);
      ASSERT_EQ(g.size(), 1u) << "tile " << t;
      EXPECT_EQ(g[0].size, 4);
      EXPECT_EQ(g[0].kind, FragmentGroup::Kind::Perpendicular);
    }
  }
}

TEST(TileSweep, ParallelPlanesFartherApartThanTheThresholdDoNotConnect) {
  const glm::vec3 n(0, 0, 1);
  // Both planes in every pixel: two groups of four per tile, front and back never mixed.
  TestDeep both(4, 4, [&](int, int) { return std::vector<Sample>{{10, n}, {14, n}}; });
  const Connectivity c = connectTiles(both.view(), TileMode::Separate, {});
  for (size_t t = 0; t < c.tileCount(); ++t) {
    const auto g = groupsOfTile(c, t);
    ASSERT_EQ(g.size(), 2u);
    for (const FragmentGroup& grp : g) {
      EXPECT_EQ(grp.size, 4);
      for (int m = 1; m < 4; ++m)
        EXPECT_EQ(both.image.fragments()[grp.fragment[m]].depth,
                  both.image.fragments()[grp.fragment[0]].depth);
    }
  }
  // A step: the left column of each tile on one plane, the right on the other. Every method
  // joins the two across a small step and none across one beyond its threshold (for depth
  // alone c / 1 unit = 25.6 pixels at c = 0.1; 100 pixels here) but the basic normal
  // difference, which has no distance in it and joins planes any distance apart.
  for (ConnectMethod m : allConnectMethods()) {
    const ConnectParams p = connectParamsFor(m);
    for (float gap : {0.01f, 100.0f}) {
      if (m == ConnectMethod::Normal) gap = 0.01f;
      TestDeep step(2, 2, [&](int x, int) {
        return std::vector<Sample>{{x == 0 ? 10.0f : 10.0f + gap, n}};
      });
      const Connectivity s = connectTiles(step.view(), TileMode::Separate, p);
      const auto g = groupsOfTile(s, 0);
      if (gap < 1.0f) {
        ASSERT_EQ(g.size(), 1u) << connectMethodName(m);
        EXPECT_EQ(g[0].size, 4) << connectMethodName(m);
      } else {
        ASSERT_EQ(g.size(), 2u) << connectMethodName(m);
        EXPECT_EQ(g[0].size, 2) << connectMethodName(m);  // each column alone
        EXPECT_EQ(g[1].size, 2) << connectMethodName(m);
      }
    }
  }
}

// The better-connection-next-step check (Fig 7.13): A_n would connect to A_T, but B_T (behind
// A_T in the same pixel) connects to it better, so A_n waits and joins B_T.
TEST(TileSweep, ABetterConnectionNextStepWaits) {
  const glm::vec3 n(0, 0, 1);
  // Pixel 0: fragments at 10 and 10.6; pixel 1: one at 10.55. connect(A0, A1) is under c
  // (a 0.55-pixel step), connect(B0, A1) is smaller (0.05).
  TestDeep d(2, 1, [&](int x, int) {
    return x == 0 ? std::vector<Sample>{{10.0f, n}, {10.6f, n}} : std::vector<Sample>{{10.55f, n}};
  });
  const ConnectParams p;
  const ConnectEnd a0 = {d.camera.pixelCentre(0, 0, 10.0f), n};
  const ConnectEnd a1 = {d.camera.pixelCentre(1, 0, 10.55f), n};
  ASSERT_LT(connectValue(p.method, p.k, a0, a1, kUnit), p.c);
  std::vector<FragmentGroup> g;
  sweepTile(d.view(), 0, 0, p, g);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].size, 1);  // A0 alone
  EXPECT_EQ(g[1].size, 2);  // B0 with A1
  EXPECT_EQ(d.image.fragments()[g[1].fragment[0]].depth, 10.55f);
}

TEST(TileSweep, ASpheresRimFormsSilhouetteGroups) {
  // A sphere of radius 9 pixels at depth 50: every pixel whose centre it covers has a front and
  // a back fragment, normals outward (eye space).
  const int size = 24;
  const glm::vec2 centre(12.0f, 12.0f);
  const float r = 9.0f;
  auto inside = [&](int x, int y) {
    return glm::length(glm::vec2(float(x) + 0.5f, float(y) + 0.5f) - centre) < r;
  };
  TestDeep d(size, size, [&](int x, int y) {
    const glm::vec2 q = glm::vec2(float(x) + 0.5f, float(y) + 0.5f) - centre;
    if (glm::length(q) >= r) return std::vector<Sample>{};
    const float h = std::sqrt(r * r - glm::dot(q, q));
    // Image y runs down, eye y up.
    return std::vector<Sample>{{50.0f - h, glm::vec3(q.x, -q.y, h) / r},
                               {50.0f + h, glm::vec3(q.x, -q.y, -h) / r}};
  });
  const Connectivity c = connectTiles(d.view(), TileMode::Overlapping, {});
  int rimTiles = 0, rimWithSilhouette = 0, silhouettes = 0, fromThree = 0;
  for (int ty = 0; ty < c.tilesY; ++ty)
    for (int tx = 0; tx < c.tilesX; ++tx) {
      int covered = 0;
      for (int s = 0; s < 4; ++s) covered += inside(tx + kSlotDx[s], ty + kSlotDy[s]);
      const auto g = groupsOfTile(c, size_t(ty) * size_t(c.tilesX) + size_t(tx));
      int here = 0;
      for (size_t k = 0; k < g.size(); ++k) {
        if (g[k].kind != FragmentGroup::Kind::Silhouette) continue;
        ++here;
        // Front, front, back, back: two pixels, each with its front and its back fragment.
        const auto& f = d.image.fragments();
        EXPECT_EQ(g[k].slot[0], g[k].slot[3]);
        EXPECT_EQ(g[k].slot[1], g[k].slot[2]);
        EXPECT_LT(f[g[k].fragment[0]].depth, 50.0f);
        EXPECT_LT(f[g[k].fragment[1]].depth, 50.0f);
        EXPECT_GT(f[g[k].fragment[2]].depth, 50.0f);
        EXPECT_GT(f[g[k].fragment[3]].depth, 50.0f);
        // The perpendicular group just before it is the configuration of Fig 7.14.
        ASSERT_GT(k, 0u);
        if (g[k - 1].size == 3) ++fromThree;
      }
      silhouettes += here;
      // Interior tiles (all four covered) have no silhouette to close.
      if (covered == 4) {
        EXPECT_EQ(here, 0) << tx << "," << ty;
      }
      if (covered == 2 || covered == 3) {
        ++rimTiles;
        rimWithSilhouette += here > 0;
      }
    }
  EXPECT_GT(silhouettes, 0);
  EXPECT_GT(fromThree, 0);                         // Fig 7.14(b) occurs
  EXPECT_GT(silhouettes - fromThree, 0);           // and Fig 7.14(a)
  EXPECT_GE(rimWithSilhouette * 10, rimTiles * 9)  // nearly the whole rim closes
      << rimWithSilhouette << " of " << rimTiles;
}

}  // namespace
}  // namespace deepimage::sampling
