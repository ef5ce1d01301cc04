#include "vedem/experiment/steady_state.hpp"

#include "vedem/core/error.hpp"
#include "vedem/integrate/frequency_solver.hpp"

namespace vedem {

SteadyStateSnapshot steady_state_snapshot(const DemSystem& sys, double omega, bool inertia,
                                          double s0) {
  using cplx = std::complex<double>;
  require_positive_finite("omega_rad_s", omega);
  FrequencySolver solver(sys, inertia);
  SteadyStateSnapshot out;
  out.plate_stiffness = solver.solve(omega).plate_stiffness;
  const auto& Q = solver.displacement();
  const std::int64_t nd = sys.dof();
  std::vector<double>& y = out.y;
  y.assign(static_cast<std::size_t>(sys.state_size()), 0.0);
  std::vector<double> yim(y.size(), 0.0);
  for (std::int64_t k = 0; k < nd; ++k) {
    y[k] = Q[k].real() * s0;
    yim[k] = Q[k].imag() * s0;
    y[nd + k] = (cplx(0.0, omega) * Q[k]).real() * s0;
  }
  const auto& contacts = sys.contacts();
  for (std::size_t ci = 0; ci < contacts.size(); ++ci) {
    const auto& c = contacts[ci];
    const auto ure = sys.contact_displacement(static_cast<int>(ci), y.data(), s0);
    const auto uim = sys.contact_displacement(static_cast<int>(ci), yim.data(), 0.0);
    const auto& law = sys.laws()[c.law];
    std::int64_t off = 2 * nd + c.z_offset;
    for (int d = 0; d < 3; ++d) {
      const GKChain& ch = d == 0 ? law.normal : law.tangential;
      const cplx u(ure[d], uim[d]);
      const cplx f = ch.stiffness(omega) * u;
      for (int i = 0; i < ch.kelvin_count(); ++i)
        y[off + i] = (f / cplx(ch.k()[i], omega * ch.c()[i])).real();
      if (ch.has_dashpot()) y[off + ch.kelvin_count()] = (f / (cplx(0.0, omega) * ch.c_m())).real();
      off += ch.internal_count();
    }
  }
  return out;
}

}  // namespace vedem
