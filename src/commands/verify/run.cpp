// run_verification: `vedem verify` as a library function (commands/verify.hpp).
#include <chrono>
#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "commands/verify/cases.hpp"
#include "commands/verify/write.hpp"
#include "vedem/commands/verify.hpp"
#include "vedem/core/format.hpp"
#include "vedem/core/timing.hpp"
#include "vedem/run/option_error.hpp"
#include "vedem/run/output_dir.hpp"

namespace vedem {

void VerifyOptions::validate() const {
  if (out_dir.empty())
    throw_option_error({"VerifyOptions::out_dir", "--out"}, "\"\"", "name an output directory");
}

VerifyRun run_verification(const VerifyOptions& opt) {
  opt.validate();
  const auto t_run = std::chrono::steady_clock::now();
  VerifyRun run;
  double identity_ratio = 0.0, cvode_modulus = 0.0;
  struct Spec {
    VerifyCase c;
    std::function<double()> measure;
  };
  auto le = [](std::string id, std::string what, double bound, std::string unit) {
    VerifyCase c;
    c.id = std::move(id);
    c.what = std::move(what);
    c.bound = bound;
    c.rule = "<=";
    c.unit = std::move(unit);
    return c;
  };
  std::vector<Spec> specs;
  specs.push_back(
      {le("prony", "GK -> Prony: max |G*_Prony / G*_GK - 1|, 1e-6..1e6 rad/s (seed 002 M-0)", 1e-9,
          "1"),
       verify_cases::prony_case});
  specs.push_back(
      {le("contact_creep",
          "9-element GK contact, constant force: max |u / (F J(t)) - 1|, 1e-4..1e4 s", 1e-9, "1"),
       verify_cases::contact_creep_case});
  specs.push_back({le("jacobian",
                      "analytic Jacobian vs central differences of the RHS, max error relative to "
                      "its row's largest entry",
                      1e-7, "1"),
                   verify_cases::jacobian_case});
  specs.push_back(
      {le("identity_phase",
          "frequency domain, one law, rigid plates: max |phase_DEM - phase_macro|, 1e-4..1e4 Hz",
          1e-6, "deg"),
       [&] { return verify_cases::identity_case(&identity_ratio); }});
  specs.push_back({le("identity_ratio",
                      "same: max change of |G*|_DEM / |G*|_macro over the frequencies", 1e-8, "1"),
                   [&] { return identity_ratio; }});
  specs.push_back({le("cvode_dsr_phase",
                      "CVODE (rtol 1e-6, condensed) DSR point at 10 Hz vs the exact steady state: "
                      "|phase error|",
                      1e-3, "deg"),
                   [&] { return verify_cases::cvode_dsr_case(&cvode_modulus); }});
  specs.push_back({le("cvode_dsr_modulus", "same: |G*| relative error", 1e-4, "1"),
                   [&] { return cvode_modulus; }});
  if (!opt.quick) {
    specs.push_back(
        {le("creep",
            "CVODE creep of a Burgers assembly vs J_ramp(t) / c, 1e-3..1e4 s: max relative error",
            5e-3, "1"),
         verify_cases::creep_case});
    specs.push_back({le("relaxation",
                        "CVODE relaxation of a Burgers assembly vs c G_ramp(t) where G >= 1e-3 "
                        "G(0): max relative error",
                        5e-3, "1"),
                     verify_cases::relaxation_case});
    VerifyCase c;
    c.id = "explicit_order";
    c.what =
        "explicit Verlet, 10 Hz DSR point at safety 0.8, 0.4, 0.2: measured order of the phase "
        "error";
    c.rule = "within";
    c.target = 2.0;
    c.bound = 0.3;
    c.unit = "1";
    specs.push_back({c, verify_cases::explicit_order_case});
  }

  for (std::size_t k = 0; k < specs.size(); ++k) {
    VerifyCase c = specs[k].c;
    const auto t0 = std::chrono::steady_clock::now();
    std::string failure;
    try {
      c.measured = specs[k].measure();
      c.passed =
          c.rule == "within" ? std::abs(c.measured - c.target) <= c.bound : c.measured <= c.bound;
    } catch (const std::exception& e) {
      c.measured = NAN;
      c.passed = false;
      failure = e.what();
    }
    if (!std::isfinite(c.measured)) c.passed = false;
    c.wall_s = seconds_since(t0);
    run.failed += c.passed ? 0 : 1;
    if (opt.progress)
      opt.progress(
          "vedem verify: [" + std::to_string(k + 1) + "/" + std::to_string(specs.size()) + "] " +
          c.id + ": " + (c.passed ? "pass" : "FAIL") + ", " + format_significant(c.measured, 3) +
          " " + c.unit + " (" +
          (c.rule == "within" ? format_significant(c.target, 3) + " +/- " : std::string("<= ")) +
          format_significant(c.bound, 3) + "), " + format_significant(c.wall_s, 3) + " s" +
          (failure.empty() ? "" : ": " + failure));
    run.cases.push_back(c);
  }
  run.wall_s = seconds_since(t_run);

  // complete or absent: a failure while writing removes what this run wrote (output_dir.hpp)
  OutputDir dir(opt.out_dir, "vedem verify", OutputDirPolicy{opt.overwrite, false, false});
  verify_command::write_verify_outputs(run, opt);
  dir.commit();
  return run;
}

}  // namespace vedem
