// vedem ramp convolution: the exact response of a linear material to a load raised with the smooth
// ramp of plate_tests.hpp (smooth_ramp) instead of a step. For t >= T:
//   X_ramp(t) = int_0^T X(t - s) r'(s) ds,   r'(s) = 140 x^3 (1 - x)^3 / T,  x = s / T
// with X the step response (creep compliance J(t) [1/Pa] or relaxation modulus G(t) [Pa]).
// Computed by 24-point Gauss-Legendre quadrature on [0, T]: exact for the polynomial and linear
// parts of X, and within 1e-14 relative for exponentials whose time constant is not far below T.
#pragma once

#include <functional>

namespace vedem {

// t_s >= ramp_s > 0 (throws vedem::Error otherwise).
double ramp_convolution(const std::function<double(double)>& step_response, double t_s,
                        double ramp_s);

}  // namespace vedem
