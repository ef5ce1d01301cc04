// vedem::calibrate model fitting: one constant GK (or Burgers, N = 1) parameter set over a whole
// master curve (points at reduced angular frequency w_r [rad/s], |G*| [Pa], phase [deg]).
//   J*(w) = J_m + F_m / (i w) + sum_k J_k / (1 + i w tau_k)
//   (J_m = 1/E_m, F_m = 1/C_m, J_k = 1/E_k, tau_k = C_k / E_k; Pa, Pa s, s)
// Objectives (means over the points):
//   seed002  seed 002 eq 35:  (G'/G'_meas - 1)^2 + (G''/G''_meas - 1)^2
//   log      |ln G* - ln G*_meas|^2 = (ln|G*| - ln|G*_meas|)^2 + (phi - phi_meas)^2, phi in rad:
//            the relative error of the complex modulus, symmetric in over- and under-prediction
//            and not dominated by a small G' near 90 deg or a small G'' near 0 deg.
// Method: (1) retardation times on a fixed log-spaced grid spanning the data's reduced-frequency
// range (tau_k = 1/w from 1/w_max to 1/w_min); J* is then linear in (J_m, F_m, J_k), and the
// objective linearised about the data (dG = -G^2 dJ) is solved by non-negative least squares
// (Lawson-Hanson); elements it sets to zero are dropped. Burgers scans its one tau over the range
// (8 per decade) and keeps the best. (2) Every parameter is refined on its logarithm (so all stay
// positive) by NLopt's L-BFGS with the analytic gradient, within bounds that keep tau within
// tau_margin_decades of the data range and compliances within wide multiples of the data's.
// Deterministic: no random starts.
#pragma once

#include <string>
#include <vector>

#include "vedem/calibrate/fit_errors.hpp"
#include "vedem/rheology/gk_model.hpp"

namespace vedem::calibrate {

enum class Objective { seed002, log };
const char* objective_name(Objective o);             // "seed002" | "log"
Objective parse_objective(const std::string& name);  // throws vedem::Error naming the value

struct MasterPoint {
  double omega_r_rad_s = 0.0;  // reduced angular frequency aT w
  double modulus_Pa = 0.0;     // |G*| / bT
  double phase_deg = 0.0;      // in (0, 90]
};

struct ModelFitOptions {
  Objective objective = Objective::log;
  int max_evaluations = 4000;         // L-BFGS function+gradient evaluations
  double tau_margin_decades = 2.0;    // refined tau_k stay within this of [1/w_max, 1/w_min]
  double relative_tolerance = 1e-10;  // on the objective, for L-BFGS
  void validate() const;
};

struct ModelFit {
  GKModel model = GKModel::maxwell(1.0, 1.0);
  int grid_size = 0;            // Kelvin elements on the NNLS grid
  int nnls_nonzero = 0;         // elements NNLS kept (the model's N)
  double objective_linear = 0;  // objective (exact, not linearised) at the NNLS solution
  double objective = 0;         // after refinement
  int evaluations = 0;
  std::string optimizer;  // how the refinement ended
  ErrorSummary errors;    // seed 002 errors against the points
  double rss_log = 0;     // sum (d ln|G*|)^2 + (d phi [rad])^2 over the points
  double seconds = 0;
};

// N >= 1 Kelvin elements on the grid (the result may hold fewer: see nnls_nonzero).
ModelFit fit_gk(const std::vector<MasterPoint>& points, int N, const ModelFitOptions& options = {});
ModelFit fit_burgers(const std::vector<MasterPoint>& points, const ModelFitOptions& options = {});

// Model selection over grid sizes N = 1, 2, ... N_max (N_max <= 0: automatic, two elements per
// decade of reduced frequency plus 2, enough for a ripple-free GK spectrum) by the Bayesian
// information criterion of a Gaussian likelihood on the log residuals, with the noise of each
// component (ln|G*| and phase) at least the replicate scatter:
//   BIC = sum_c [ n ln s_c^2 + RSS_c / s_c^2 ] + k ln(2 n),   s_c^2 = max(sigma_c^2, RSS_c / n)
// (n points, k = 2 + 2 N parameters). When the fit is down to the replicate scatter this is the
// BIC with known noise; when misfit beyond it remains (time-temperature superposition that does
// not hold exactly, say) that misfit is treated as noise of unknown size, so extra elements must
// earn their ln(2n) each. sigma = 0 (no replicates): the unknown-variance BIC. The scan stops once
// 3 successive grid sizes fail to improve the best BIC.
struct SelectionCandidate {
  int grid_size = 0, N = 0, k = 0;
  double objective = 0, rss_log = 0, chi2 = 0, bic = 0, seconds = 0;
  ErrorSummary errors;
};

// A candidate's record of fit f at grid size grid_size (chi2 and bic left for the caller).
SelectionCandidate selection_candidate(const ModelFit& f, int grid_size);

struct SelectionReport {
  std::string criterion;  // one line: which BIC form and noise
  double sigma_lnG = 0, sigma_phi_rad = 0;
  std::vector<SelectionCandidate> candidates;
  int chosen = -1;  // index into candidates
};

struct ModelSelection {
  ModelFit best;
  SelectionReport report;
};

ModelSelection select_gk(const std::vector<MasterPoint>& points, int N_max, double sigma_lnG,
                         double sigma_phi_rad, const ModelFitOptions& options = {});

// The grid sizes select_gk scans: N_max as given, or (N_max <= 0) two per decade of the points'
// reduced frequency plus 2; never more than the points allow.
int selection_grid_limit(const std::vector<MasterPoint>& points, int N_max);

// select_gk's criterion from the residual sums of n points, RSS of ln|G*| and of phase [rad^2],
// with k parameters; chi2 = RSS_G / s_G^2 + RSS_phi / s_phi^2.
struct BicValue {
  double bic = 0, chi2 = 0;
};
BicValue selection_bic(double rss_lnG, double rss_phase_rad2, std::size_t n, int k,
                       double sigma_lnG, double sigma_phi_rad);

// Joint refinement: a fitted model refined together with the shift factors of each temperature
// group (the data at their own frequencies and moduli; group ref_group keeps its shifts, which
// fixes Tref), minimising the same objective over
//   G*_pred(T_g, w) = bT_g G*_model(aT_g w).
// Starts from the model and the (model-free) shifts given; vertical = false keeps bT = 1.
struct ShiftedPoint {
  double omega_rad_s = 0.0;  // as measured
  double modulus_Pa = 0.0;
  double phase_deg = 0.0;
  int group = 0;  // temperature index into log10_aT / log10_bT
};

struct JointFit {
  ModelFit fit;  // errors against the points reduced with the refined shifts
  std::vector<double> log10_aT, log10_bT;
};

JointFit refine_with_shifts(const std::vector<ShiftedPoint>& points, const GKModel& start,
                            std::vector<double> log10_aT, std::vector<double> log10_bT,
                            int ref_group, bool vertical, const ModelFitOptions& options = {});

// The mean objective at log-parameters p = ln[J_m, F_m, J_1, tau_1, ..., J_N, tau_N] and, when
// `gradient` is given, its exact gradient (exposed for the finite-difference test).
double gk_objective(const std::vector<MasterPoint>& points, const std::vector<double>& p,
                    Objective objective, std::vector<double>* gradient);

}  // namespace vedem::calibrate
