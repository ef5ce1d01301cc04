// curve_csv: the text of `vedem curve`'s output (commands/curve.hpp).
#include <complex>
#include <cstdio>

#include "vedem/commands/curve.hpp"
#include "vedem/core/error.hpp"

namespace vedem {

namespace {

std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string curve_csv(const GKModel& model, const std::vector<double>& freq_Hz) {
  std::string out = std::string(kCurveHeader) + "\n";
  for (double f : freq_Hz) {
    require_positive_finite("freq_Hz", f);
    const double w = omega_from_hz(f);
    const std::complex<double> J = model.compliance(w);
    const std::complex<double> G = model.modulus(w);
    out += g17(f) + "," + g17(w) + "," + g17(std::abs(G)) + "," + g17(model.phase_deg(w)) + "," +
           g17(G.real()) + "," + g17(G.imag()) + "," + g17(J.real()) + "," + g17(-J.imag()) + "\n";
  }
  return out;
}

}  // namespace vedem
