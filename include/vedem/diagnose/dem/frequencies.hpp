// vedem::diagnose::dem frequencies: where the DEM of a diagnosis is solved and how its answers are
// read at the data's points.
//   reduced range       [lo, hi] = the smallest and largest a_T f over the points, each shifted by
//                       the model's own fitted log10 a_T of its temperature group [Hz]
//   calibration grid    4 log-spaced reduced frequencies per decade over [lo, hi], ends included
//                       (ceil(4 log10(hi / lo)) + 1 of them, at least 2) [Hz]
//   chosen frequencies  of one isotherm: its distinct physical frequencies when there are at most
//                       n, else n log-spaced from the lowest to the highest [Hz]
//   ratio_at            r(f) = X*_DEM / X*_law at the chosen frequencies, interpolated linearly in
//                       log f (ln|r| and arg r, i.e. ln r), held constant beyond the ends [-]
#pragma once

#include <complex>
#include <utility>
#include <vector>

#include "vedem/diagnose/extended_model.hpp"

namespace vedem::diagnose::dem {

std::pair<double, double> reduced_range(const ExtendedModel& m,
                                        const std::vector<DataPoint>& points);

std::vector<double> calibration_grid(double lo_Hz, double hi_Hz);

// Two frequencies within a relative 1e-9 count as one.
std::vector<double> chosen_frequencies(std::vector<double> f_Hz, int n);

// f_Hz ascending, r of the same size (at least one).
std::complex<double> ratio_at(const std::vector<double>& f_Hz,
                              const std::vector<std::complex<double>>& r, double x_Hz);

}  // namespace vedem::diagnose::dem
