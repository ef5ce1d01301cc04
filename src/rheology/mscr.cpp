#include "vedem/rheology/mscr.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vedem/core/error.hpp"

namespace vedem {

void MscrProtocol::validate() const {
  if (stresses_Pa.empty()) throw Error("mscr stresses_Pa is empty: give at least one stress");
  for (std::size_t i = 0; i < stresses_Pa.size(); ++i)
    if (!(stresses_Pa[i] > 0.0 && std::isfinite(stresses_Pa[i])))
      throw Error("mscr stresses_Pa[" + std::to_string(i) + "] = " + format_value(stresses_Pa[i]) +
                  " must be positive and finite");
  if (cycles < 1) throw Error("mscr cycles = " + std::to_string(cycles) + " must be >= 1");
  if (conditioning_cycles < 0)
    throw Error("mscr conditioning_cycles = " + std::to_string(conditioning_cycles) +
                " must be >= 0");
  require_positive_finite("mscr creep_s", creep_s);
  require_positive_finite("mscr recovery_s", recovery_s);
  if (total_cycles() > 100000)
    throw Error("mscr: " + std::to_string(total_cycles()) +
                " cycles in all; at most 100000 are allowed");
}

int MscrProtocol::total_cycles() const {
  return conditioning_cycles + cycles * static_cast<int>(stresses_Pa.size());
}

int MscrProtocol::cycle_stress_index(int k) const {
  if (k < 0 || k >= total_cycles())
    throw Error("mscr cycle " + std::to_string(k) + " is outside 0.." +
                std::to_string(total_cycles() - 1));
  if (k < conditioning_cycles) return -1;
  return (k - conditioning_cycles) / cycles;
}

double MscrProtocol::cycle_stress_Pa(int k) const {
  const int i = cycle_stress_index(k);
  return stresses_Pa[i < 0 ? 0 : i];
}

const MscrStressResult& MscrResult::at(double stress_Pa) const {
  for (const auto& r : per_stress)
    if (std::abs(r.stress_Pa - stress_Pa) <= 1e-9 * stress_Pa) return r;
  throw Error("MSCR result has no stress " + format_value(stress_Pa) + " Pa");
}

MscrResult evaluate_mscr(const MscrProtocol& p, const std::vector<MscrCycle>& cycles) {
  p.validate();
  if (static_cast<int>(cycles.size()) != p.total_cycles())
    throw Error("MSCR evaluation: " + std::to_string(cycles.size()) +
                " cycles given, the protocol has " + std::to_string(p.total_cycles()));
  MscrResult out;
  out.cycles = cycles;
  out.per_stress.resize(p.stresses_Pa.size());
  for (std::size_t i = 0; i < p.stresses_Pa.size(); ++i)
    out.per_stress[i].stress_Pa = p.stresses_Pa[i];
  for (const MscrCycle& c : cycles) {
    if (c.stress_index < 0) continue;
    if (!(c.ec - c.e0 > 0.0))
      throw Error("MSCR cycle " + std::to_string(c.k + 1) +
                  ": creep strain e1 = " + format_value(c.ec - c.e0) + " must be positive");
    out.per_stress[c.stress_index].R_fraction += c.R() / p.cycles;
    out.per_stress[c.stress_index].Jnr_1_Pa += c.Jnr_1_Pa() / p.cycles;
  }
  const auto& lo = out.per_stress.front();
  const auto& hi = out.per_stress.back();
  out.R_diff_fraction = (lo.R_fraction - hi.R_fraction) / lo.R_fraction;
  out.Jnr_diff_fraction = (hi.Jnr_1_Pa - lo.Jnr_1_Pa) / lo.Jnr_1_Pa;
  return out;
}

namespace {

// Linear law: gamma(t) = sum over the pulses of s_k (J(t - t_k) - J(t - t_k - creep_s)), each
// term once its time has come. Strains are left limits: at t_k the pulse is not yet on, at
// t_k + creep_s it is not yet off (as T 350 reads the end of creep).
double linear_strain(const GKModel& m, const MscrProtocol& p, double t) {
  double g = 0.0;
  for (int k = 0; k < p.total_cycles(); ++k) {
    const double tk = p.cycle_start_s(k);
    if (t <= tk) break;
    const double s = p.cycle_stress_Pa(k);
    g += s * m.creep_compliance(t - tk);
    if (t > tk + p.creep_s) g -= s * m.creep_compliance(t - tk - p.creep_s);
  }
  return g;
}

// Walks the nonlinear law through the protocol; calls visit(i, strain) for each requested time in
// order (reached by an exact advance from the start of its phase). Left limits, as above.
template <class Visit>
void walk_nonlinear(const FlowMemoryLaw& law, const MscrProtocol& p,
                    const std::vector<double>& times, Visit visit) {
  FlowMemoryState s = FlowMemoryState::at_rest(law);
  std::size_t next = 0;
  double t = 0.0;
  for (int k = 0; k < p.total_cycles(); ++k) {
    const double tk = p.cycle_start_s(k);
    const double sig = p.cycle_stress_Pa(k);
    const double ends[2] = {tk + p.creep_s, tk + p.period_s()};
    const double stress[2] = {sig, 0.0};
    for (int ph = 0; ph < 2; ++ph) {
      // requested times inside (t, ends[ph]]
      while (next < times.size() && times[next] <= ends[ph]) {
        FlowMemoryState c = s;
        advance_constant_stress(law, c, stress[ph], times[next] - t);
        // At t_k itself the load is not yet on.
        visit(next, flow_memory_strain(law, c, (ph == 0 && times[next] <= tk) ? 0.0 : stress[ph]));
        ++next;
      }
      advance_constant_stress(law, s, stress[ph], ends[ph] - t);
      t = ends[ph];
    }
  }
}

}  // namespace

std::vector<double> mscr_strain_curve(const FlowMemoryLaw& law, const MscrProtocol& p,
                                      const std::vector<double>& times) {
  p.validate();
  law.validate();
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (!(times[i] >= 0.0 && times[i] <= p.duration_s()))
      throw Error("MSCR curve time[" + std::to_string(i) + "] = " + format_value(times[i]) +
                  " s is outside the protocol's 0.." + format_value(p.duration_s()) + " s");
    if (i > 0 && !(times[i] > times[i - 1]))
      throw Error("MSCR curve times must increase: time[" + std::to_string(i) +
                  "] = " + format_value(times[i]) + " s");
  }
  std::vector<double> out(times.size(), 0.0);
  if (law.is_linear()) {
    for (std::size_t i = 0; i < times.size(); ++i) out[i] = linear_strain(law.model, p, times[i]);
  } else {
    walk_nonlinear(law, p, times, [&](std::size_t i, double g) { out[i] = g; });
  }
  return out;
}

MscrResult predict_mscr(const FlowMemoryLaw& law, const MscrProtocol& p) {
  p.validate();
  law.validate();
  // The three strains of each cycle: at its start (load not yet on), at the end of creep (load
  // still on) and at the end of recovery.
  std::vector<MscrCycle> cycles(p.total_cycles());
  if (law.is_linear()) {
    for (int k = 0; k < p.total_cycles(); ++k) {
      MscrCycle& c = cycles[k];
      c.k = k;
      c.stress_Pa = p.cycle_stress_Pa(k);
      c.stress_index = p.cycle_stress_index(k);
      const double tk = p.cycle_start_s(k);
      c.e0 = linear_strain(law.model, p, tk);
      c.ec = linear_strain(law.model, p, tk + p.creep_s);
      c.er = linear_strain(law.model, p, tk + p.period_s());
    }
  } else {
    FlowMemoryState s = FlowMemoryState::at_rest(law);
    for (int k = 0; k < p.total_cycles(); ++k) {
      MscrCycle& c = cycles[k];
      c.k = k;
      c.stress_Pa = p.cycle_stress_Pa(k);
      c.stress_index = p.cycle_stress_index(k);
      c.e0 = flow_memory_strain(law, s, 0.0);
      advance_constant_stress(law, s, c.stress_Pa, p.creep_s);
      c.ec = flow_memory_strain(law, s, c.stress_Pa);
      advance_constant_stress(law, s, 0.0, p.recovery_s);
      c.er = flow_memory_strain(law, s, 0.0);
    }
  }
  return evaluate_mscr(p, cycles);
}

}  // namespace vedem
