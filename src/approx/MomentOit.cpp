// Moment-based OIT (Munstermann, Krumpen, Klein and Peters 2018). Pass one sums per pixel the
// absorbance A_i = -ln(1 - a_i) and its moments of the warped depth x in [-1, 1]: power moments
// A_i x_i^k (k = 1..4, 6 or 8), or trigonometric moments A_i exp(i j phi_i) (j = 1..2, 3 or 4) of
// the depth as a phase. Pass two bounds the absorbance in front of each fragment from the moments
// (four power moments: the closed-form Hamburger bound of moment shadow mapping, Peters and Klein
// 2015; otherwise MomentBounds.h), shades each fragment by exp(-that), and normalises like WBOIT
// so the total coverage is exact.
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "approx/ApproxMethods.h"
#include "approx/MomentBounds.h"

namespace deepimage::approx {
namespace {

// The paper's recommendations for four power moments in 32-bit floats.
constexpr double kMomentBias = 5e-7;
constexpr double kOverestimation = 0.25;
constexpr float kMaxAlpha = 0.9999f;  // keeps -ln(1 - a) finite
// Six and eight power moments: the four-moment strength (we compute in double; the paper's
// larger float biases cost eight moments their lead), towards the vectors of the paper's code.
constexpr double kBias6 = 5e-7, kBias8 = 5e-7;
constexpr double kBiasVector6[6] = {0, 0.48, 0, 0.451, 0, 0.45};
constexpr double kBiasVector8[8] = {0, 0.75, 0, 0.67666666666666667,
                                    0, 0.63, 0, 0.60030303030303034};
// Trigonometric moments bias towards 0 (the moments of a uniform phase). The wrapping zone, the
// phases no depth maps to, is the paper's 0.1 pi: x in [-1, 1] maps to phase (x + 1) 0.95 pi.
constexpr double kTrigBias = 1e-6;
constexpr double kWrappingZone = 0.1 * std::numbers::pi;

double phaseOf(double x) {
  return (x + 1.0) * (std::numbers::pi - 0.5 * kWrappingZone);
}

double warpDepth(float z, float nearPlane, float farPlane) {
  const double l = std::log(std::max(double(z), 1e-30));
  const double ln = std::log(double(nearPlane)), lf = std::log(double(farPlane));
  return std::clamp(2.0 * (l - ln) / (lf - ln) - 1.0, -1.0, 1.0);
}

// The fraction of the total absorbance in front of depth x, from moments b[1..4] / b0.
double absorbanceInFront(const double* m, double x) {
  // Bias towards the moments of a wide distribution, so the Hankel matrix is well conditioned.
  const double bias[4] = {0.0, 0.375, 0.0, 0.375};
  double b[5] = {1.0, 0, 0, 0, 0};
  for (int k = 0; k < 4; ++k) b[k + 1] = (1.0 - kMomentBias) * m[k] + kMomentBias * bias[k];
  // Solve the Hankel system H c = (1, x, x^2), H_jk = b[j + k], by LDL^T (H is positive definite).
  const double d0 = 1.0;
  const double l10 = b[1], l20 = b[2];
  const double d1 = b[2] - l10 * l10 * d0;
  const double l21 = (b[3] - l20 * l10 * d0) / d1;
  const double d2 = b[4] - l20 * l20 * d0 - l21 * l21 * d1;
  double y0 = 1.0, y1 = x - l10 * y0, y2 = x * x - l20 * y0 - l21 * y1;
  y0 /= d0;
  y1 /= d1;
  y2 /= d2;
  const double c2 = y2, c1 = y1 - l21 * c2, c0 = y0 - l10 * c1 - l20 * c2;
  // The other two support points of the bounding distribution: roots of c0 + c1 z + c2 z^2.
  const double p = c1 / c2, q = c0 / c2;
  const double r = std::sqrt(std::max(0.25 * p * p - q, 0.0));
  const double z0 = x, z1 = -0.5 * p - r, z2 = -0.5 * p + r;
  const double f0 = kOverestimation, f1 = z1 < x ? 1.0 : 0.0, f2 = z2 < x ? 1.0 : 0.0;
  // The quadratic through (z_j, f_j) by divided differences, then sum_k coefficient_k b[k].
  const double f01 = (f1 - f0) / (z1 - z0), f12 = (f2 - f1) / (z2 - z1);
  const double f012 = (f12 - f01) / (z2 - z0);
  const double a2 = f012, a1 = f01 - f012 * (z0 + z1), a0 = f0 - f01 * z0 + f012 * z0 * z1;
  const double fraction = a0 + a1 * b[1] + a2 * b[2];
  return std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : kOverestimation;
}

}  // namespace

glm::vec4 resolveMoments(const ApproxTechnique& t, std::span<const Fragment> arrival,
                         glm::vec4 background) {
  using Complex = std::complex<double>;
  const uint32_t n = t.k;  // power moments, or complex trigonometric moments
  double b0 = 0.0;
  std::vector<double> power(n, 0.0);
  std::vector<Complex> trig(n, 0.0);
  for (const Fragment& fragment : arrival) {
    const float a = std::min(unpackSrgb8Alpha8(fragment.rgba).a, kMaxAlpha);
    const double absorbance = -std::log(1.0 - double(a));
    const double x = warpDepth(fragment.depth, t.nearPlane, t.farPlane);
    b0 += absorbance;
    if (t.trigonometric) {
      const Complex z = std::polar(1.0, phaseOf(x));
      Complex zk = 1.0;
      for (Complex& ck : trig) ck += absorbance * (zk *= z);
    } else {
      double xk = 1.0;
      for (double& mk : power) mk += absorbance * (xk *= x);
    }
  }
  if (b0 <= 0.0) return background;
  for (double& mk : power) mk /= b0;
  for (Complex& ck : trig) ck /= b0;
  // The biased, normalised moments with b[0] = 1, for the general bounds.
  std::vector<double> b(n + 1, 1.0);
  std::vector<Complex> c(n + 1, 1.0);
  if (t.trigonometric) {
    for (uint32_t k = 0; k < n; ++k) c[k + 1] = (1.0 - kTrigBias) * trig[k];
  } else if (n > 4) {
    const double bias = n == 6 ? kBias6 : kBias8;
    const double* vector = n == 6 ? kBiasVector6 : kBiasVector8;
    for (uint32_t k = 0; k < n; ++k) b[k + 1] = (1.0 - bias) * power[k] + bias * vector[k];
  }
  auto inFront = [&](double x) {
    if (t.trigonometric) return trigonometricMomentBound(c, phaseOf(x), kOverestimation);
    if (n > 4) return powerMomentBound(b, x, kOverestimation);
    return absorbanceInFront(power.data(), x);
  };
  glm::vec3 sumColor(0.0f);
  float sumAlpha = 0.0f;
  for (const Fragment& fragment : arrival) {
    const glm::vec4 f = unpackSrgb8Alpha8(fragment.rgba);
    const double x = warpDepth(fragment.depth, t.nearPlane, t.farPlane);
    const float transmittance = float(std::exp(-b0 * inFront(x)));
    sumColor += glm::vec3(f) * (f.a * transmittance);
    sumAlpha += f.a * transmittance;
  }
  // The total coverage from the unclamped alphas, as the exact composite has it.
  float revealage = 1.0f;
  for (const Fragment& fragment : arrival) revealage *= 1.0f - unpackSrgb8Alpha8(fragment.rgba).a;
  const glm::vec3 color =
      sumAlpha > 0.0f ? sumColor / sumAlpha * (1.0f - revealage) : glm::vec3(0.0f);
  return overBackground(color, revealage, background);
}

}  // namespace deepimage::approx
