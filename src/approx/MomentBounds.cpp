// The moment bounds of MomentBounds.h in double precision: small dense complex solves (at most
// 5 x 5, on the stack: this runs once per fragment) and the roots of the kernel polynomial by
// Durand-Kerner iteration.
#include "approx/MomentBounds.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>

namespace deepimage::approx {
namespace {

using Complex = std::complex<double>;
constexpr size_t kMax = 5;  // 8 power moments: a 5 x 5 Hankel matrix
using Vector = std::array<Complex, kMax>;
using Matrix = std::array<Vector, kMax>;

// Solves A x = b (the leading n x n part) by Gaussian elimination with partial pivoting; false
// when A is singular.
bool solve(size_t n, Matrix a, Vector b, Vector& x) {
  for (size_t c = 0; c < n; ++c) {
    size_t p = c;
    for (size_t r = c + 1; r < n; ++r)
      if (std::abs(a[r][c]) > std::abs(a[p][c])) p = r;
    if (std::abs(a[p][c]) == 0.0) return false;
    std::swap(a[p], a[c]);
    std::swap(b[p], b[c]);
    for (size_t r = c + 1; r < n; ++r) {
      const Complex f = a[r][c] / a[c][c];
      for (size_t k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  for (size_t r = n; r-- > 0;) {
    Complex s = b[r];
    for (size_t k = r + 1; k < n; ++k) s -= a[r][k] * x[k];
    x[r] = s / a[r][r];
  }
  return true;
}

// The roots of q[0] + q[1] z + ... + q[m] z^m (Durand-Kerner, from points on a circle), into
// z[1..m].
void roots(size_t m, const Vector& q, Vector& out) {
  Vector monic{};
  for (size_t k = 0; k <= m; ++k) monic[k] = q[k] / q[m];
  Vector z{};
  for (size_t i = 0; i < m; ++i)
    z[i] = std::polar(1.0, 0.4 + 2.0 * std::numbers::pi * double(i) / double(m));
  // Quadratic convergence for simple roots; clustered roots converge linearly, hence the cap.
  for (int iteration = 0; iteration < 80; ++iteration) {
    double change = 0.0;  // the largest squared step relative to its root
    for (size_t i = 0; i < m; ++i) {
      Complex p = 1.0;  // the monic polynomial at z[i], by Horner
      for (size_t k = m; k-- > 0;) p = p * z[i] + monic[k];
      Complex d = 1.0;
      for (size_t j = 0; j < m; ++j)
        if (j != i) d *= z[i] - z[j];
      const Complex step = p / d;
      z[i] -= step;
      change = std::max(change, std::norm(step) / (1.0 + std::norm(z[i])));
    }
    if (change < 1e-24) break;
  }
  for (size_t i = 0; i < m; ++i) out[i + 1] = z[i];
}

// Weights w at the n points z with sum_i w_i z_i^k = moments[k], k = 0..n-1.
bool weights(size_t n, const Vector& z, const Vector& moments, Vector& w) {
  Matrix v{};
  for (size_t i = 0; i < n; ++i) {
    Complex zk = 1.0;
    for (size_t k = 0; k < n; ++k, zk *= z[i]) v[k][i] = zk;
  }
  return solve(n, v, moments, w);
}

}  // namespace

double powerMomentBound(std::span<const double> b, double x, double overestimation) {
  const size_t n = (b.size() - 1) / 2;
  assert(n + 1 <= kMax);
  Matrix h{};
  Vector u{}, moments{};
  double xj = 1.0;
  for (size_t j = 0; j <= n; ++j, xj *= x) {
    u[j] = xj;
    moments[j] = b[j];
    for (size_t k = 0; k <= n; ++k) h[j][k] = b[j + k];
  }
  Vector q{}, z{}, w{};
  if (!solve(n + 1, h, u, q)) return overestimation;
  roots(n, q, z);
  z[0] = x;
  for (size_t i = 1; i <= n; ++i) z[i] = z[i].real();  // real for a positive definite H
  if (!weights(n + 1, z, moments, w)) return overestimation;
  double fraction = overestimation * w[0].real();
  for (size_t i = 1; i <= n; ++i)
    if (z[i].real() < x) fraction += w[i].real();
  return std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : overestimation;
}

double trigonometricMomentBound(std::span<const Complex> c, double phi, double overestimation) {
  const size_t m = c.size() - 1;
  assert(m + 1 <= kMax);
  Matrix t{};
  Vector u{}, moments{};
  const Complex z0 = std::polar(1.0, phi);
  Complex zj = 1.0;
  for (size_t j = 0; j <= m; ++j, zj *= z0) {
    u[j] = std::conj(zj);
    moments[j] = c[j];
    for (size_t k = 0; k <= m; ++k) t[j][k] = k >= j ? c[k - j] : std::conj(c[j - k]);
  }
  Vector q{}, z{}, w{};
  if (!solve(m + 1, t, u, q)) return overestimation;
  roots(m, q, z);
  z[0] = z0;
  if (!weights(m + 1, z, moments, w)) return overestimation;
  double fraction = overestimation * w[0].real();
  for (size_t i = 1; i <= m; ++i) {
    double a = std::arg(z[i]);
    if (a < 0.0) a += 2.0 * std::numbers::pi;
    if (a < phi) fraction += w[i].real();
  }
  return std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : overestimation;
}

}  // namespace deepimage::approx
