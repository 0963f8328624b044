#pragma once
// The moment bounds behind moment-based OIT (Munstermann et al. 2018), for any number of
// moments: from a pixel's normalised moments, the share of its absorbance in front of a depth.
// Both follow the canonical-representation construction of Peters et al. 2017: the kernel
// polynomial q = M^-1 u(x) of the moment matrix M vanishes at the other support points of the
// distribution with the given moments that has the most mass at x; the weights at those points
// come from matching the moments; the bound sums the weights in front, plus `overestimation`
// times the weight at x itself.
#include <complex>
#include <span>

namespace deepimage::approx {

// b[0..2n]: normalised, biased power moments (b[0] = 1) of warped depths in [-1, 1]; the Hankel
// matrix H_jk = b[j + k], j, k = 0..n. The share of the absorbance in front of x, in [0, 1].
double powerMomentBound(std::span<const double> b, double x, double overestimation);

// c[0..m]: normalised, biased trigonometric moments c_j = sum_i w_i exp(i j phi_i) (c[0] = 1);
// the Toeplitz matrix T_jk = c[k - j] (c[-j] = conj(c[j])). The share in front of the phase
// phi in [0, 2 pi): the weights at support points of smaller phase.
double trigonometricMomentBound(std::span<const std::complex<double>> c, double phi,
                                double overestimation);

}  // namespace deepimage::approx
