// The moment bounds of MomentBounds.h in double precision: small dense complex solves (at most
// 5 x 5) and the roots of the kernel polynomial by Durand-Kerner iteration.
#include "approx/MomentBounds.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace deepimage::approx {
namespace {

using Complex = std::complex<double>;
using Matrix = std::vector<std::vector<Complex>>;

// Solves A x = b by Gaussian elimination with partial pivoting; false when A is singular.
bool solve(Matrix a, std::vector<Complex> b, std::vector<Complex>& x) {
  const size_t n = b.size();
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
  x.assign(n, 0.0);
  for (size_t r = n; r-- > 0;) {
    Complex s = b[r];
    for (size_t k = r + 1; k < n; ++k) s -= a[r][k] * x[k];
    x[r] = s / a[r][r];
  }
  return true;
}

// The roots of q[0] + q[1] z + ... + q[m] z^m (Durand-Kerner, from points on a circle).
std::vector<Complex> roots(const std::vector<Complex>& q) {
  const size_t m = q.size() - 1;
  std::vector<Complex> monic(q.size());
  for (size_t k = 0; k <= m; ++k) monic[k] = q[k] / q[m];
  std::vector<Complex> z(m);
  for (size_t i = 0; i < m; ++i)
    z[i] = std::polar(1.0, 0.4 + 2.0 * std::numbers::pi * double(i) / double(m));
  for (int iteration = 0; iteration < 500; ++iteration) {
    double change = 0.0;
    for (size_t i = 0; i < m; ++i) {
      Complex p = 1.0;  // the monic polynomial at z[i], by Horner
      for (size_t k = m; k-- > 0;) p = p * z[i] + monic[k];
      Complex d = 1.0;
      for (size_t j = 0; j < m; ++j)
        if (j != i) d *= z[i] - z[j];
      const Complex step = p / d;
      z[i] -= step;
      change = std::max(change, std::abs(step));
    }
    if (change < 1e-14) break;
  }
  return z;
}

// Weights w at the points z with sum_i w_i z_i^k = moments[k], k = 0..m.
bool weights(const std::vector<Complex>& z, std::span<const Complex> moments,
             std::vector<Complex>& w) {
  const size_t n = z.size();
  Matrix v(n, std::vector<Complex>(n));
  for (size_t k = 0; k < n; ++k)
    for (size_t i = 0; i < n; ++i) v[k][i] = std::pow(z[i], int(k));
  return solve(v, std::vector<Complex>(moments.begin(), moments.begin() + long(n)), w);
}

}  // namespace

double powerMomentBound(std::span<const double> b, double x, double overestimation) {
  const size_t n = (b.size() - 1) / 2;
  Matrix h(n + 1, std::vector<Complex>(n + 1));
  std::vector<Complex> u(n + 1);
  for (size_t j = 0; j <= n; ++j) {
    u[j] = std::pow(x, int(j));
    for (size_t k = 0; k <= n; ++k) h[j][k] = b[j + k];
  }
  std::vector<Complex> q;
  if (!solve(h, u, q)) return overestimation;
  std::vector<Complex> z = {x};
  for (Complex r : roots(q)) z.push_back(r.real());  // real for a positive definite H
  std::vector<Complex> w;
  std::vector<Complex> moments(b.begin(), b.begin() + long(n + 1));
  if (!weights(z, moments, w)) return overestimation;
  double fraction = overestimation * w[0].real();
  for (size_t i = 1; i < z.size(); ++i)
    if (z[i].real() < x) fraction += w[i].real();
  return std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : overestimation;
}

double trigonometricMomentBound(std::span<const Complex> c, double phi, double overestimation) {
  const size_t m = c.size() - 1;
  Matrix t(m + 1, std::vector<Complex>(m + 1));
  std::vector<Complex> u(m + 1);
  const Complex z0 = std::polar(1.0, phi);
  for (size_t j = 0; j <= m; ++j) {
    u[j] = std::conj(std::pow(z0, int(j)));
    for (size_t k = 0; k <= m; ++k) t[j][k] = k >= j ? c[k - j] : std::conj(c[j - k]);
  }
  std::vector<Complex> q;
  if (!solve(t, u, q)) return overestimation;
  std::vector<Complex> z = {z0};
  for (Complex r : roots(q)) z.push_back(r);
  std::vector<Complex> w;
  if (!weights(z, c, w)) return overestimation;
  double fraction = overestimation * w[0].real();
  for (size_t i = 1; i < z.size(); ++i) {
    double a = std::arg(z[i]);
    if (a < 0.0) a += 2.0 * std::numbers::pi;
    if (a < phi) fraction += w[i].real();
  }
  return std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : overestimation;
}

}  // namespace deepimage::approx
