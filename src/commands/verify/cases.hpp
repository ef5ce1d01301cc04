// The cases of `vedem verify` (commands/verify.hpp): each builds its small system, runs it and
// returns the measured value; the bound, rule and unit are set by run_verification's table.
// Internal to the verify command.
#pragma once

namespace vedem::verify_cases {

// GK -> Prony: max |G*_Prony / G*_GK - 1| over 1e-6..1e6 rad/s (seed 002 M-0) [-].
double prony_case();
// One 9-element GK contact under constant force: max |u / (F J(t)) - 1| over 1e-4..1e4 s [-].
double contact_creep_case();
// Analytic Jacobian vs central differences of the RHS (core/jacobian_check.hpp): the max error of
// an entry relative to its row's largest analytic entry [-].
double jacobian_case();
// Frequency domain, one law, rigid plates: max |phase_DEM - phase_macro| [deg] over 1e-4..1e4
// Hz; the max change of the modulus ratio goes to *ratio_change [-].
double identity_case(double* ratio_change);
// CVODE DSR point at 10 Hz vs the exact steady state: |phase error| [deg]; the |G*| relative
// error goes to *modulus_error [-].
double cvode_dsr_case(double* modulus_error);
// CVODE creep of a Burgers assembly vs J_ramp(t) / c: max relative error [-].
double creep_case();
// CVODE relaxation of the same assembly vs c G_ramp(t) where G >= 1e-3 G(0): max relative error.
double relaxation_case();
// Explicit Verlet at safety 0.8, 0.4, 0.2: the measured order of the phase error [-].
double explicit_order_case();

}  // namespace vedem::verify_cases
