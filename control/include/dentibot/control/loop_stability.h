// What the linearised loops' stability analyses share
// (control/lateral_force_loop.h, control/freeze_yield.h): the spectral
// radius of a loop's one-period map, and the smallest loop gain at which
// it reaches 1. Header-only; Eigen's fixed-size matrices, no heap.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <complex>

namespace dentibot::control {

template <int N>
double spectralRadius(const Eigen::Matrix<double, N, N>& M) {
  const Eigen::EigenSolver<Eigen::Matrix<double, N, N>> eig(M, false);
  double rho = 0.0;
  for (int i = 0; i < N; ++i) rho = std::max(rho, std::abs(eig.eigenvalues()[i]));
  return rho;
}

// The smallest g in (0, g_max] at which rho(g) reaches 1: the first
// unstable g on a grid of 400, then bisection to 1e-6 below it; g_max if
// rho stays below 1 up to it.
template <class SpectralRadius>
double firstUnstableGain(const SpectralRadius& rho, double g_max) {
  if (rho(g_max) < 1.0) return g_max;
  const int grid = 400;
  double lo = 0.0, hi = g_max;
  for (int i = 1; i <= grid; ++i) {
    const double g = g_max * i / grid;
    if (rho(g) >= 1.0) {
      hi = g;
      lo = g_max * (i - 1) / grid;
      break;
    }
  }
  while (hi - lo > 1e-6) {
    const double mid = 0.5 * (lo + hi);
    (rho(mid) >= 1.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace dentibot::control
