// The approximate OIT methods against the exact composite: exact where each should be, WBOIT's
// closed form, and which of them depend on the order fragments arrive in.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "deepimage/ApproxOit.h"
#include "deepimage/Composite.h"
#include "deepimage/Error.h"

namespace deepimage {
namespace {

// A random list in arrival order: depths in [1, 60], alpha codes in [lo, hi].
std::vector<Fragment> randomList(std::mt19937& rng, size_t n, uint32_t alphaLo = 20,
                                 uint32_t alphaHi = 230) {
  std::uniform_int_distribution<uint32_t> code(0, 255), alpha(alphaLo, alphaHi);
  std::uniform_real_distribution<float> depth(1.0f, 60.0f);
  std::vector<Fragment> list(n);
  for (Fragment& f : list)
    f = {code(rng) | (code(rng) << 8) | (code(rng) << 16) | (alpha(rng) << 24), depth(rng)};
  return list;
}

glm::vec4 exact(std::vector<Fragment> list, glm::vec4 background) {
  std::sort(list.begin(), list.end(),
            [](const Fragment& a, const Fragment& b) { return a.key() < b.key(); });
  return compositeOver(list, background);
}

float maxDiff(glm::vec4 a, glm::vec4 b) {
  const glm::vec4 d = glm::abs(a - b);
  return std::max({d.r, d.g, d.b, d.a});
}

const glm::vec4 kBackground(0.05f, 0.1f, 0.2f, 1.0f);

std::vector<ApproxTechnique> everyMethod() {
  std::vector<ApproxTechnique> all = allApproxTechniques();
  all.push_back(parseApproxTechnique("MLAB:k=1"));
  all.push_back(parseApproxTechnique("KBUFFER:k=1"));
  all.push_back(parseApproxTechnique("AT:nodes=1"));
  return all;
}

TEST(ApproxOit, NamesParseBackToThemselves) {
  for (const ApproxTechnique& t : everyMethod()) {
    EXPECT_TRUE(isApproxTechnique(t.name())) << t.name();
    EXPECT_EQ(parseApproxTechnique(t.name()).name(), t.name());
  }
  EXPECT_EQ(parseApproxTechnique("mlab").name(), "MLAB:k=4");
  EXPECT_EQ(parseApproxTechnique("at").name(), "AT:nodes=8");
  EXPECT_EQ(parseApproxTechnique("Kbuffer:K=16").k, 16u);
  EXPECT_EQ(parseApproxTechnique("wboit:weight=EQ10").weight, WboitWeight::Eq10);
  EXPECT_FALSE(isApproxTechnique("BMA-RBS-L"));
  EXPECT_FALSE(isApproxTechnique("MLABX"));
  for (const char* bad :
       {"MLAB:k=0", "MLAB:k=65", "MLAB:k=", "MLAB:k=4x", "MLAB:nodes=4", "AT:k=8",
        "WBOIT:weight=eq6", "WBOIT:k=4", "MBOIT:moments=5", "KBUFFER:k=-1", "OIT"})
    EXPECT_THROW(parseApproxTechnique(bad), Error) << bad;
}

TEST(ApproxOit, MemoryAndPassesAreTheDocumentedFormats) {
  EXPECT_EQ(parseApproxTechnique("WBOIT").memoryPerPixel(), 9u);
  EXPECT_EQ(parseApproxTechnique("MLAB:k=8").memoryPerPixel(), 64u);
  EXPECT_EQ(parseApproxTechnique("KBUFFER:k=16").memoryPerPixel(), 136u);
  EXPECT_EQ(parseApproxTechnique("AT:nodes=8").memoryPerPixel(), 72u);
  EXPECT_EQ(parseApproxTechnique("AT").geometryPasses(), 2u);
  EXPECT_EQ(parseApproxTechnique("MLAB").geometryPasses(), 1u);
  EXPECT_EQ(parseApproxTechnique("MBOIT").memoryPerPixel(), 28u);
  EXPECT_EQ(parseApproxTechnique("MBOIT").geometryPasses(), 2u);
  EXPECT_FALSE(parseApproxTechnique("MBOIT:moments=4").orderDependent());
  EXPECT_FALSE(parseApproxTechnique("WBOIT").orderDependent());
  EXPECT_TRUE(parseApproxTechnique("KBUFFER").orderDependent());
}

TEST(ApproxOit, EveryMethodIsExactForOneFragment) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<Fragment> one = randomList(rng, 1, 0, 255);
    for (const ApproxTechnique& t : everyMethod())
      EXPECT_LE(maxDiff(resolveApproxPixel(t, one, kBackground), exact(one, kBackground)), 1e-6f)
          << t.name() << " rgba " << std::hex << one[0].rgba;
  }
  for (const ApproxTechnique& t : everyMethod())
    EXPECT_EQ(resolveApproxPixel(t, {}, kBackground), kBackground) << t.name();
}

TEST(ApproxOit, KBufferIsExactForOpaqueFragmentsNearestFirst) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<Fragment> list = randomList(rng, 5 + trial % 40, 255, 255);
    std::sort(list.begin(), list.end(),
              [](const Fragment& a, const Fragment& b) { return a.key() < b.key(); });
    for (uint32_t k : {1u, 4u, 8u, 16u}) {
      ApproxTechnique t = parseApproxTechnique("KBUFFER:k=" + std::to_string(k));
      EXPECT_EQ(resolveApproxPixel(t, list, kBackground), exact(list, kBackground)) << k;
    }
  }
}

// No layer merges, no fragment reaches the tail, no node is removed: each is the exact composite.
TEST(ApproxOit, MlabKBufferAndAtAreExactWhenKCoversTheDepthComplexity) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 200; ++trial) {
    const uint32_t k = std::array{4u, 8u, 16u}[trial % 3];
    std::vector<Fragment> list = randomList(rng, 1 + trial % k, 0, 255);
    const glm::vec4 want = exact(list, kBackground);
    const std::string n = std::to_string(k);
    EXPECT_EQ(resolveApproxPixel(parseApproxTechnique("KBUFFER:k=" + n), list, kBackground), want);
    EXPECT_LE(
        maxDiff(resolveApproxPixel(parseApproxTechnique("MLAB:k=" + n), list, kBackground), want),
        2e-6f);
    EXPECT_LE(
        maxDiff(resolveApproxPixel(parseApproxTechnique("AT:nodes=" + n), list, kBackground), want),
        2e-6f);
  }
}

// Three fragments A (depth 1), B (3), C (2) and what each method makes of them with one slot.
Fragment at(float depth, uint32_t rgba) {
  return {rgba, depth};
}
const Fragment kA = at(1.0f, 0x80204080u), kB = at(3.0f, 0x60f01020u), kC = at(2.0f, 0xa01080f0u);

// MLAB, k = 1: A and B merge into one layer at A's depth, then C, behind it by depth, merges
// behind the two: A over B over C, where the exact order is A over C over B.
TEST(ApproxOit, MlabMergesLaterFragmentsBehindTheMergedLayer) {
  const std::vector<Fragment> arrival{kA, kB, kC};
  const std::vector<Fragment> merged{kA, kB, kC};  // front to back as MLAB composites them
  const glm::vec4 got = resolveApproxPixel(parseApproxTechnique("MLAB:k=1"), arrival, kBackground);
  EXPECT_LE(maxDiff(got, compositeOver(merged, kBackground)), 1e-6f);
  EXPECT_GT(maxDiff(got, exact(arrival, kBackground)), 1e-2f);
}

// k-buffer, k = 1: C is kept, A pushes it to the tail, B goes over it in the tail:
// A over (B over C).
TEST(ApproxOit, KBufferBlendsTheTailInArrivalOrder) {
  const std::vector<Fragment> arrival{kC, kA, kB};
  const std::vector<Fragment> blended{kA, kB, kC};
  const glm::vec4 got =
      resolveApproxPixel(parseApproxTechnique("KBUFFER:k=1"), arrival, kBackground);
  EXPECT_LE(maxDiff(got, compositeOver(blended, kBackground)), 1e-6f);
  EXPECT_GT(maxDiff(got, exact(arrival, kBackground)), 1e-2f);
}

// AT, one node: B's node is folded into A's, so B is shaded by the transmittance behind both:
// C = cA aA + cB aB (1 - aA)(1 - aB), T = (1 - aA)(1 - aB).
TEST(ApproxOit, AdaptiveTransparencyFoldsTheExtraNodeForward) {
  const std::vector<Fragment> arrival{kA, kB};
  const glm::vec4 a = unpackSrgb8Alpha8(kA.rgba), b = unpackSrgb8Alpha8(kB.rgba);
  const float t = (1.0f - a.a) * (1.0f - b.a);
  const glm::vec3 c = glm::vec3(a) * a.a + glm::vec3(b) * (b.a * t);
  const glm::vec4 want(c + glm::vec3(kBackground) * t, 1.0f - t * (1.0f - kBackground.a));
  const glm::vec4 got =
      resolveApproxPixel(parseApproxTechnique("AT:nodes=1"), arrival, kBackground);
  EXPECT_LE(maxDiff(got, want), 1e-6f);
  EXPECT_GT(maxDiff(got, exact(arrival, kBackground)), 1e-2f);
}

// Two layers far apart in depth: the moments place the absorbance, so the far layer is
// attenuated by about the near one's alpha (exactly, without the overestimation bias) while the
// total coverage is exact; WBOIT's eq 9 weighs both layers nearly alike here.
TEST(ApproxOit, MomentsSeparateTwoDistantLayers) {
  const std::vector<Fragment> arrival{at(40.0f, 0x8000ff00u), at(2.0f, 0x800000ffu)};
  const glm::vec4 want = exact(arrival, kBackground);
  ApproxTechnique moments = parseApproxTechnique("MBOIT");
  const glm::vec4 got = resolveApproxPixel(moments, arrival, kBackground);
  EXPECT_LE(maxDiff(got, want), 0.03f);
  EXPECT_NEAR(got.a, want.a, 1e-6f);
  EXPECT_LT(maxDiff(got, want), maxDiff(resolveApproxPixel(parseApproxTechnique("WBOIT:weight=eq9"),
                                                           arrival, kBackground),
                                        want));
}

// McGuire and Bavoil's eq 6 for two fragments, with each weight written out here from the paper:
// C = (c1 a1 w1 + c2 a2 w2) / (a1 w1 + a2 w2) (1 - (1 - a1)(1 - a2)) + C0 (1 - a1)(1 - a2),
// where w(z, a) = a * clamp(g(z), 0.01, 3000) and g is eq 7, 8, 9 or (unclamped above) eq 10.
TEST(ApproxOit, WboitMatchesItsClosedFormOnTwoFragments) {
  const auto g = [](WboitWeight w, double z) {
    const double n = 0.1, f = 100.0;
    switch (w) {
      case WboitWeight::Eq7:
        return std::clamp(10.0 / (1e-5 + std::pow(z / 5, 2) + std::pow(z / 200, 6)), 1e-2, 3e3);
      case WboitWeight::Eq8:
        return std::clamp(10.0 / (1e-5 + std::pow(z / 10, 3) + std::pow(z / 200, 6)), 1e-2, 3e3);
      case WboitWeight::Eq9: return std::clamp(0.03 / (1e-5 + std::pow(z / 200, 4)), 1e-2, 3e3);
      case WboitWeight::Eq10: {
        const double d = std::clamp((1 / z - 1 / n) / (1 / f - 1 / n), 0.0, 1.0);
        return std::max(1e-2, 3e3 * std::pow(1 - d, 3));
      }
    }
    return 0.0;
  };
  std::mt19937 rng(17);
  for (WboitWeight weight :
       {WboitWeight::Eq7, WboitWeight::Eq8, WboitWeight::Eq9, WboitWeight::Eq10}) {
    ApproxTechnique t;
    t.weight = weight;
    for (int trial = 0; trial < 100; ++trial) {
      std::vector<Fragment> two = randomList(rng, 2);
      two[1].depth = two[0].depth * (trial % 2 ? 1.5f : 20.0f);  // near and far weights differ
      const glm::vec4 f1 = unpackSrgb8Alpha8(two[0].rgba), f2 = unpackSrgb8Alpha8(two[1].rgba);
      const double w1 = f1.a * g(weight, two[0].depth), w2 = f2.a * g(weight, two[1].depth);
      const double reveal = (1.0 - f1.a) * (1.0 - f2.a);
      const glm::vec4 got = resolveApproxPixel(t, two, kBackground);
      for (int c = 0; c < 3; ++c) {
        const double want =
            (f1[c] * f1.a * w1 + f2[c] * f2.a * w2) / (f1.a * w1 + f2.a * w2) * (1.0 - reveal) +
            kBackground[c] * reveal;
        EXPECT_NEAR(got[c], want, 1e-5) << t.name() << " channel " << c;
      }
      EXPECT_NEAR(got.a, 1.0 - reveal * (1.0 - kBackground.a), 1e-6);
    }
  }
}

// WBOIT sums commute, so reversing the arrival order changes only float rounding; the others
// keep or merge what arrives first, so on deep enough lists the reversed order gives another
// image, and one that is not the exact composite. Alphas are low, so that fragments behind the
// 16th still show.
TEST(ApproxOit, OnlyWboitIsIndependentOfArrivalOrder) {
  std::mt19937 rng(19);
  for (const ApproxTechnique& t : allApproxTechniques()) {
    float largest = 0.0f, offExact = 0.0f;
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<Fragment> list = randomList(rng, 40, 5, 60);
      std::vector<Fragment> reversed(list.rbegin(), list.rend());
      const glm::vec4 a = resolveApproxPixel(t, list, kBackground);
      const glm::vec4 b = resolveApproxPixel(t, reversed, kBackground);
      largest = std::max(largest, maxDiff(a, b));
      offExact = std::max(offExact, maxDiff(a, exact(list, kBackground)));
    }
    if (t.orderDependent())
      EXPECT_GT(largest, 1e-3f) << t.name();
    else
      EXPECT_LT(largest, 1e-5f) << t.name();
    EXPECT_GT(offExact, 1e-3f) << t.name() << " is exact on 40-deep lists: not an approximation";
  }
}

TEST(ApproxOit, ResolvingADeepImageIsEachPixelsResolve) {
  std::mt19937 rng(23);
  const int w = 37, h = 29;
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> fragments;
  for (int p = 0; p < w * h; ++p) {
    for (const Fragment& f : randomList(rng, rng() % 12)) fragments.push_back(f);
    offsets.push_back(fragments.size());
  }
  const DeepImage image(w, h, offsets, fragments);
  for (const ApproxTechnique& t : allApproxTechniques()) {
    const Image out = resolveApprox(image, kBackground, t);
    ASSERT_EQ(out.width, w);
    ASSERT_EQ(out.height, h);
    for (size_t p = 0; p < image.pixelCount(); ++p)
      ASSERT_EQ(out.pixels[p], resolveApproxPixel(t, image.pixel(p), kBackground)) << t.name();
  }
}

}  // namespace
}  // namespace deepimage
