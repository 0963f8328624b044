// Moment-based OIT with 4, 6 and 8 power moments and 2, 3 and 4 trigonometric moments: the
// bounds reproduce a distribution they can represent exactly, a pixel with few enough fragments
// gets the canonical transmittance, and more moments come closer on a deep pixel.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "approx/MomentBounds.h"
#include "deepimage/ApproxOit.h"
#include "deepimage/Composite.h"
#include "deepimage/Error.h"

namespace deepimage {
namespace {

const glm::vec4 kBackground(0.05f, 0.1f, 0.2f, 1.0f);
constexpr double kOverestimation = 0.25;  // the paper's, as MomentOit.cpp uses

float maxDiff(glm::vec4 a, glm::vec4 b) {
  const glm::vec4 d = glm::abs(a - b);
  return std::max({d.r, d.g, d.b, d.a});
}

glm::vec4 exact(std::vector<Fragment> list) {
  std::sort(list.begin(), list.end(),
            [](const Fragment& a, const Fragment& b) { return a.key() < b.key(); });
  return compositeOver(list, kBackground);
}

// A distribution of n + 1 atoms, one of them at the point asked about, is its own canonical
// representation there: the bound is the mass strictly in front plus the overestimation times
// the atom's own mass, to rounding.
TEST(ApproxOitMoments, PowerBoundsReproduceADistributionOfNPlusOneAtoms) {
  for (int n : {2, 3, 4}) {
    std::vector<double> x, w;
    for (int i = 0; i <= n; ++i) {
      x.push_back(-0.8 + 1.5 * double(i) / double(n));
      w.push_back(1.0 + double(i % 3));
    }
    double total = 0.0;
    for (double wi : w) total += wi;
    std::vector<double> b(size_t(2 * n + 1), 0.0);
    for (size_t i = 0; i < x.size(); ++i)
      for (size_t k = 0; k < b.size(); ++k) b[k] += w[i] / total * std::pow(x[i], double(k));
    double front = 0.0;
    for (size_t j = 0; j < x.size(); ++j) {
      const double want = front + kOverestimation * w[j] / total;
      EXPECT_NEAR(approx::powerMomentBound(b, x[j], kOverestimation), want, 1e-8)
          << 2 * n << " moments, atom " << j;
      front += w[j] / total;
    }
  }
}

TEST(ApproxOitMoments, TrigonometricBoundsReproduceADistributionOfMPlusOneAtoms) {
  for (int m : {2, 3, 4}) {
    std::vector<double> phi, w;
    for (int i = 0; i <= m; ++i) {
      phi.push_back(0.3 + 5.0 * double(i) / double(m));  // phases in [0.3, 5.3] of [0, 2 pi)
      w.push_back(1.0 + double((i + 1) % 3));
    }
    double total = 0.0;
    for (double wi : w) total += wi;
    std::vector<std::complex<double>> c(size_t(m + 1), 0.0);
    for (size_t i = 0; i < phi.size(); ++i)
      for (size_t k = 0; k < c.size(); ++k)
        c[k] += w[i] / total * std::polar(1.0, double(k) * phi[i]);
    double front = 0.0;
    for (size_t j = 0; j < phi.size(); ++j) {
      const double want = front + kOverestimation * w[j] / total;
      EXPECT_NEAR(approx::trigonometricMomentBound(c, phi[j], kOverestimation), want, 1e-8)
          << m << " trigonometric moments, atom " << j;
      front += w[j] / total;
    }
  }
}

// Fragments at distinct depths, alphas 0.3-0.6.
std::vector<Fragment> layers(size_t n) {
  const uint32_t colours[] = {0x0000ffu, 0x00ff00u, 0xff0000u, 0x00ffffu, 0xff00ffu,
                              0xffff00u, 0x808080u, 0x2060a0u, 0xa06020u};
  std::vector<Fragment> list;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t alpha = 80 + uint32_t(i * 37 % 80);
    list.push_back({colours[i % 9] | (alpha << 24), 1.5f * std::pow(1.9f, float(i))});
  }
  std::reverse(list.begin(), list.end());  // arrival far to near: the order does not matter
  return list;
}

// What MBOIT gives when the bound is the canonical one: fragment i shaded by
// exp(-(absorbance in front + 0.25 its own)), normalised so the coverage is exact.
glm::vec4 canonical(const std::vector<Fragment>& arrival) {
  std::vector<Fragment> list = arrival;
  std::sort(list.begin(), list.end(),
            [](const Fragment& a, const Fragment& b) { return a.key() < b.key(); });
  glm::dvec3 sum(0.0);
  double sumAlpha = 0.0, front = 0.0, reveal = 1.0;
  for (const Fragment& f : list) {
    const glm::vec4 c = unpackSrgb8Alpha8(f.rgba);
    const double absorbance = -std::log(1.0 - double(c.a));
    const double t = std::exp(-(front + kOverestimation * absorbance));
    sum += glm::dvec3(glm::vec3(c)) * (double(c.a) * t);
    sumAlpha += double(c.a) * t;
    front += absorbance;
    reveal *= 1.0 - double(c.a);
  }
  const glm::dvec3 colour = sum / sumAlpha * (1.0 - reveal);
  return glm::vec4(glm::vec3(colour + glm::dvec3(glm::vec3(kBackground)) * reveal),
                   float(1.0 - reveal * (1.0 - kBackground.a)));
}

ApproxTechnique named(const char* name) {
  ApproxTechnique t = parseApproxTechnique(name);
  t.nearPlane = 1.0f;
  t.farPlane = 400.0f;
  return t;
}

TEST(ApproxOitMoments, FewEnoughFragmentsGetTheCanonicalTransmittance) {
  // 2n moments represent n + 1 depths: 4 power moments 3 fragments, ..., 4 trigonometric 5.
  // To the bias's share: the Hankel matrices of 6 and 8 moments are ill conditioned, so the
  // 5e-7 bias moves their answer more than it moves 4 power or any trigonometric moments.
  const struct {
    const char* name;
    size_t fragments;
    float tolerance;
  } cases[] = {{"MBOIT:moments=4", 3, 2e-4f}, {"MBOIT:moments=6", 4, 2e-3f},
               {"MBOIT:moments=8", 5, 5e-3f}, {"MBOIT:trig=2", 3, 2e-4f},
               {"MBOIT:trig=3", 4, 2e-4f},    {"MBOIT:trig=4", 5, 2e-4f}};
  for (const auto& c : cases) {
    const std::vector<Fragment> list = layers(c.fragments);
    const glm::vec4 got = resolveApproxPixel(named(c.name), list, kBackground);
    EXPECT_LE(maxDiff(got, canonical(list)), c.tolerance) << c.name;
    // and one more fragment than that is not represented exactly
    const std::vector<Fragment> more = layers(c.fragments + 2);
    EXPECT_GT(maxDiff(resolveApproxPixel(named(c.name), more, kBackground), canonical(more)), 1e-2f)
        << c.name;
  }
}

TEST(ApproxOitMoments, OneColourAndOneFragmentAreExact) {
  for (const char* name :
       {"MBOIT:moments=6", "MBOIT:moments=8", "MBOIT:trig=2", "MBOIT:trig=3", "MBOIT:trig=4"}) {
    std::vector<Fragment> grey = layers(7);
    for (Fragment& f : grey) f.rgba = (f.rgba & 0xff000000u) | 0x406080u;
    EXPECT_LE(maxDiff(resolveApproxPixel(named(name), grey, kBackground), exact(grey)), 1e-5f)
        << name;
    const std::vector<Fragment> one = layers(1);
    EXPECT_LE(maxDiff(resolveApproxPixel(named(name), one, kBackground), exact(one)), 1e-6f)
        << name;
  }
}

// Deep pixels (12 fragments of random colour, alpha and depth): on average over many, each step
// up in moments (4, 6, 8 power; 2, 3, 4 trigonometric) comes closer to the exact composite.
TEST(ApproxOitMoments, MoreMomentsComeCloserOnDeepPixels) {
  std::mt19937 rng(23);
  std::uniform_int_distribution<uint32_t> code(0, 255), alpha(40, 160);
  std::uniform_real_distribution<float> logDepth(0.0f, std::log(300.0f));
  std::vector<std::vector<Fragment>> pixels(300);
  for (auto& list : pixels)
    for (int i = 0; i < 12; ++i)
      list.push_back({code(rng) | (code(rng) << 8) | (code(rng) << 16) | (alpha(rng) << 24),
                      1.0f + std::exp(logDepth(rng))});
  for (const auto& names :
       {std::vector<const char*>{"MBOIT:moments=4", "MBOIT:moments=6", "MBOIT:moments=8"},
        std::vector<const char*>{"MBOIT:trig=2", "MBOIT:trig=3", "MBOIT:trig=4"}}) {
    double previous = 1e9;
    for (const char* name : names) {
      double error = 0.0;
      for (const auto& list : pixels)
        error += maxDiff(resolveApproxPixel(named(name), list, kBackground), exact(list));
      error /= double(pixels.size());
      EXPECT_LT(error, previous) << name;
      previous = error;
    }
  }
}

TEST(ApproxOitMoments, NamesMemoryAndBadCounts) {
  EXPECT_EQ(parseApproxTechnique("mboit:moments=6").name(), "MBOIT:moments=6");
  EXPECT_EQ(parseApproxTechnique("MBOIT:trig=3").name(), "MBOIT:trig=3");
  EXPECT_TRUE(parseApproxTechnique("MBOIT:trig=3").trigonometric);
  EXPECT_EQ(parseApproxTechnique("MBOIT:moments=8").memoryPerPixel(), 4u + 32u + 8u);
  EXPECT_EQ(parseApproxTechnique("MBOIT:trig=4").memoryPerPixel(), 4u + 32u + 8u);
  EXPECT_EQ(parseApproxTechnique("MBOIT:trig=2").geometryPasses(), 2u);
  EXPECT_FALSE(parseApproxTechnique("MBOIT:trig=2").orderDependent());
  EXPECT_THROW(parseApproxTechnique("MBOIT:moments=5"), Error);
  EXPECT_THROW(parseApproxTechnique("MBOIT:trig=1"), Error);
  EXPECT_THROW(parseApproxTechnique("MBOIT:trig=8"), Error);
}

}  // namespace
}  // namespace deepimage
