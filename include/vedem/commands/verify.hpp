// vedem::run_verification: what `vedem verify [--quick] --out DIR` does. Runs the physics checks
// that say whether this build computes what it should, each against a closed form or an exact
// answer with a bound that comes from the numerics, and writes DIR/summary.json and DIR/verify.csv:
//   prony           GK -> Prony interconversion: G*(w) of the Prony series equals 1/J*(w)
//                   (max relative difference over 1e-6..1e6 rad/s; round-off of the eigen-free
//                   partial fractions, bound 1e-9)
//   contact_creep   one 9-element GK contact under constant force, exact-exponential update vs the
//                   closed-form creep compliance over 1e-4..1e4 s (exact for constant force up to
//                   round-off; bound 1e-9 relative)
//   jacobian        analytic Jacobian of a small DEM system vs central differences of its RHS (the
//                   system is linear, so only round-off separates them; bound 1e-7 relative to the
//                   largest entry)
//   identity        frequency domain, rigid plates, one law: phase_DEM = phase_macro and a constant
//                   modulus ratio over 1e-4..1e4 Hz (docs/DESIGN.md section 1; bounds 1e-6 deg,
//                   1e-8)
//   cvode_dsr       time domain CVODE (rtol 1e-6, condensed solver) DSR point at 10 Hz vs the
//                   frequency-domain steady state with inertia (measured error / rtol ~ 70 deg on
//                   this case; bound 1e-3 deg in phase, 1e-4 in |G*|)
// and, in a full run (not --quick):
//   creep           CVODE creep of a Burgers assembly (loaded plate) vs the closed-form J(t) over
//                   the geometric constant, ramp convolved (bound 5e-3 relative; measured ~7e-6)
//   relaxation      CVODE relaxation of the same assembly vs c G(t), G the exact Prony relaxation
//                   modulus, ramp convolved, where G >= 1e-3 G(0) (bound 5e-3)
//   explicit_order  explicit Verlet at three steps: measured convergence order of the phase error
//                   (2 +/- 0.3; step ratio from the step counts)
// Every case records measured value, bound, unit, pass/fail and wall time. SI units.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace vedem {

struct VerifyCase {
  std::string id, what;
  double measured = 0.0, bound = 0.0;  // passes when the rule holds
  std::string rule;     // "<=" (measured <= bound) or "within" (|measured - target| <= bound)
  double target = 0.0;  // for "within"
  std::string unit;
  bool passed = false;
  double wall_s = 0.0;
};

struct VerifyOptions {
  bool quick = false;  // leave out the time-domain histories (creep, relaxation, explicit_order)
  std::string out_dir;
  // --overwrite: replace a previous vedem run in out_dir (only the files its summary.json lists);
  // without it such a directory is refused (run/output_dir.hpp).
  bool overwrite = false;
  std::function<void(const std::string&)> progress;  // one line per case (may be empty)
  // Throws vedem::Error (run/option_error.hpp form) for an empty out_dir.
  void validate() const;
};

struct VerifyRun {
  std::vector<VerifyCase> cases;
  int failed = 0;
  double wall_s = 0.0;
};

// Validates the options, runs every case (a failing case does not stop the others) and writes
// the outputs.
VerifyRun run_verification(const VerifyOptions& options);

}  // namespace vedem
