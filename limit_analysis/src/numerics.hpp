#pragma once
// Small numerical kernels shared by the limit-analysis sources: exponential integrals that
// stay exact and continuous as the growth rate goes to zero (no 0/0 at tan phi = 0).
#include <cmath>
#include <complex>

namespace demla::la::detail {

// integral_0^h exp(x t) dt = expm1(x h) / x, and h at x = 0. expm1 keeps full relative
// accuracy for tiny x h, so the value is continuous in x through 0.
inline double exp_integral(double x, double h) {
  if (x == 0.0) return h;
  return std::expm1(x * h) / x;
}

// exp(z) - 1 for complex z without cancellation when |z| is small.
inline std::complex<double> expm1(std::complex<double> z) {
  const double x = z.real();
  const double y = z.imag();
  const double s = std::sin(0.5 * y);
  return {std::expm1(x) * std::cos(y) - 2.0 * s * s, std::exp(x) * std::sin(y)};
}

}  // namespace demla::la::detail
