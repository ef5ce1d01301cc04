// vedem::calibrate master curve: model-free shift factors of time-temperature superposition (TTS)
// from isotherms (frequency sweeps at fixed temperatures).
//   reduced frequency   w_r = aT(T) w,      master modulus   G*_ref(w_r) = G*(T, w) / bT(T)
// Method (pairwise, adjacent isotherms, then accumulated to Tref):
//   1. each isotherm gets two curves in x = log10 w: p(x) for log10|G*| and q(x) for the phase in
//      degrees; by default the piecewise-linear interpolants of its points (no smoothing bias; with
//      31 points over 3 decades the interpolation error is ~0.01 deg), or least-squares
//      polynomials (poly_degree 1-6) for sparse or noisy isotherms. Each is used over its own
//      frequency range only, never extrapolated;
//   2. the colder isotherm A is moved by s = log10 aT(A) - log10 aT(B) along x onto the warmer B,
//      and the mean squared distance of the curves over their overlap in x is minimised:
//        horizontal only:  D(s) = mean [ ((pA(x - s) - pB(x)) / sG)^2 + ((qA(x - s) - qB(x)) /
//        sP)^2 ]
//      with sG = 1/ln 10 and sP = 180/pi (the defaults), i.e. the squared distance of ln G* =
//      ln|G*| + i phi, the complex modulus' own relative error and the measure the model fit uses;
//        with vertical shifts: the phase, which a vertical shift leaves unchanged, fixes s alone
//        (D = mean ((qA - qB)/sP)^2), and the vertical step is then the mean offset
//        v = mean (pB(x) - pA(x - s)) that makes the pair overlap in |G*| as well. Where the phase
//        does not locate s (its best match sits at the edge of the allowed overlap: a phase
//        plateau, or phase curves of different shapes, along which horizontal and vertical shift
//        trade without limit), the pair falls back to the horizontal-only s and v is the offset
//        left there; the pair's note says so.
//      The overlap moves continuously with s, so D is continuous; s is scanned on a fine grid over
//      every position that leaves an overlap of at least min_overlap_fraction of the shorter
//      isotherm, and the best grid point is refined by golden section
//      (core/golden_section.hpp).
//   3. log10 aT and log10 bT are summed from pair to pair and referred to Tref (aT = bT = 1 there).
//      A Tref between measured temperatures takes the shift of the Lagrange polynomial through
//      the (up to) four isotherms nearest to it: shifts curve with T (WLF), so the straight line
//      between two neighbours is biased. A curve of only two or three isotherms (a window of a
//      wider set) can borrow that curvature: tref_support gives the wider set's shifts, matched
//      to the curve's own by one common offset.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace vedem::calibrate {

struct IsothermPoint {
  double omega_rad_s = 0.0;
  double modulus_Pa = 0.0;
  double phase_deg = 0.0;
};

struct Isotherm {
  double T_C = 0.0;
  std::vector<IsothermPoint> points;  // any order, at least 3 distinct frequencies
};

struct MasterCurveOptions {
  std::optional<double> Tref_C;  // default: the middle measured temperature (the lower of two)
  bool vertical = false;         // fit vertical shift factors bT as well
  double sigma_log10G = 0.0;     // distance scales; <= 0 (either): the complex-log metric,
  double sigma_phase_deg = 0.0;  // sG = 1/ln 10 log10 Pa and sP = 180/pi deg
  int poly_degree = 0;  // 0: piecewise-linear interpolation of the data; 1-6: LS polynomial
  double min_overlap_fraction = 0.25;  // of the shorter isotherm's log-frequency range
  double scan_step_decades = 0.01;
  // Shifts of a wider set of isotherms of the same material (log10 aT per temperature [C], any
  // reference; e.g. the master curve of every isotherm), used only to place a Tref that is not a
  // measured temperature: the curve's own log10 aT are matched to them by their mean offset and
  // the (up to) four support temperatures nearest to Tref give its shift. Empty: the curve's own
  // isotherms. Horizontal shifts only; vertical shifts keep their own interpolation.
  std::vector<double> tref_support_T_C, tref_support_log10_aT;

  void validate() const;  // throws vedem::Error naming the field, its value and the rule
};

struct PairShift {
  double T_cold_C = 0.0, T_warm_C = 0.0;
  double log10_aT_step = 0.0;  // log10 aT(cold) - log10 aT(warm): > 0 for a normal material
  double log10_bT_step = 0.0;  // log10 bT(cold) - log10 bT(warm) (0 without vertical shifts)
  double overlap_decades = 0.0;
  double rms_log10G = 0.0;  // residual distance of the pair at the optimum, log10 Pa
  double rms_phase_deg = 0.0;
  std::string note;  // when the pair needed the fallback or its match sits at the overlap limit
  // The best match lies at the edge of the allowed overlap (min_overlap_fraction): the isotherms
  // barely overlap (or do not superpose), so the pairwise overlap does not locate the shift.
  bool at_overlap_limit = false;
};

struct MasterCurve {
  double Tref_C = 0.0;
  bool vertical = false;
  std::vector<double> T_C;       // ascending
  std::vector<double> log10_aT;  // per temperature, 0 at Tref
  std::vector<double> log10_bT;  // per temperature, 0 at Tref; all 0 without vertical shifts
  std::vector<PairShift> pairs;  // adjacent pairs, coldest first
  double sigma_log10G = 0.0, sigma_phase_deg = 0.0;  // the distance scales used
  bool sigma_estimated = false;                      // true for the default (complex-log) scales
  std::string method;  // one line describing the method and its settings
};

// Throws vedem::Error with fewer than 2 isotherms ("TTS needs at least 2 temperatures"), an
// isotherm with fewer than 3 frequencies, two isotherms at one temperature, a non-positive value,
// or a pair whose frequency ranges cannot overlap by the required amount.
MasterCurve build_master_curve(const std::vector<Isotherm>& isotherms,
                               const MasterCurveOptions& options = {});

}  // namespace vedem::calibrate
