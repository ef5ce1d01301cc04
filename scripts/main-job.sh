#!/usr/bin/env bash
# The main job: installs missing packages, builds vedem (Release) and runs the headline studies,
# leaving everything in OUT (default out/main-job) with an index, OUT/README.md.
#   bash scripts/main-job.sh [OUT]
# Steps: vedem fit of TFHRC PTF lane 1 (model auto = GK with N by BIC, and Burgers; disagreeing
# replicates scaled onto the reference, the fit's default), vedem fit of seed 002's M-0 GK master
# curve at 30 C (auto and Burgers), vedem diagnose of lane 1 with a Burgers baseline, also through
# the DEM of a small cubic specimen (causes, extension, error budget, gain), vedem mscr of lane 1
# (the MSCR test predicted from the sweeps against its measurement), vedem verify --quick, vedem specimen of seed 002's 3642-particle specimen (state size,
# Jacobian nonzeros, assembly time), and frequency-domain DSR sweeps (vedem simulate) with GK and
# Burgers contacts on a small cubic specimen and at 10 Hz on the seed 002 specimen (each of those
# two given at most VEDEM_SEED002_TIMEOUT_S seconds, default 120), a 0.01 Hz DSR point at equal
# accuracy by CVODE (rtol = "auto") and by the density-scaled explicit peer (mass_scale = "auto")
# beside the exact answer, and a creep run against the closed-form Burgers compliance. A few
# minutes on 2 cores.
# Environment: VEDEM_BUILD_DIR (default build) is the CMake build directory.
set -uo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
out="${1:-out/main-job}"
build="${VEDEM_BUILD_DIR:-build}"
seed002_timeout="${VEDEM_SEED002_TIMEOUT_S:-120}"
t_start=$(date +%s)

say() { echo "main-job: $*" >&2; }
die() { say "error: $*"; exit 1; }

bash scripts/install-deps.sh || die "installing the packages failed (scripts/install-deps.sh; run as root)"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null || die "cmake configure failed"
make -C "$build" -j2 vedem_cli >/dev/null || die "the build failed (make -C $build vedem_cli)"
vedem="$root/$build/vedem"
[ -x "$vedem" ] || die "$vedem was not built"

mkdir -p "$out" || die "cannot create $out"
out=$(cd "$out" && pwd)
rows=()      # index rows: name|status|seconds|headline
# run NAME TIMEOUT_S COMMAND...: runs one step with its stdout and stderr in OUT/NAME.log.
run() {
  local name=$1 limit=$2
  shift 2
  say "$name: $*"
  local t0 rc status
  t0=$(date +%s)
  rm -rf "${out:?}/$name"
  if [ "$limit" -gt 0 ]; then
    timeout "$limit" "$@" >"$out/$name.log" 2>&1
  else
    "$@" >"$out/$name.log" 2>&1
  fi
  rc=$?
  case $rc in
    0) status=ok ;;
    124) status="stopped after ${limit} s (finished points are kept)" ;;
    *) status="failed (exit $rc): $(grep -m1 'error' "$out/$name.log")" ;;
  esac
  local dt=$(( $(date +%s) - t0 ))
  say "$name: $status, $dt s"
  rows+=("$name|$status|$dt")
}

# ---- fits
lanes=data/tfhrc_ptf_binders_lanes1-5.csv
run fit_lane1_auto 0 "$vedem" fit --data "$lanes" --material ptf-lane-1 --model auto --out "$out/fit_lane1_auto"
run fit_lane1_burgers 0 "$vedem" fit --data "$lanes" --material ptf-lane-1 --model burgers --out "$out/fit_lane1_burgers"
if [ -f data/seed002_gk_params.csv ]; then
  run fit_seed002_M-0_auto 0 "$vedem" fit --data data/seed002_gk_params.csv --material M-0 --tref 30 --model auto \
    --out "$out/fit_seed002_M-0_auto"
  run fit_seed002_M-0_burgers 0 "$vedem" fit --data data/seed002_gk_params.csv --material M-0 --tref 30 \
    --model burgers --out "$out/fit_seed002_M-0_burgers"
fi

# ---- what the lab data say the model gets wrong (discrepancy analysis, Burgers baseline)
run diagnose_lane1_burgers 0 "$vedem" diagnose --data "$lanes" --material ptf-lane-1 --model burgers --tref 46 \
  --dem examples/diagnose_dem_lane1.toml --out "$out/diagnose_lane1_burgers"

# ---- the physics checks of this build
run verify 0 "$vedem" verify --quick --out "$out/verify"

# ---- the seed 002 specimen and its assembled system
run specimen_seed002 "$seed002_timeout" "$vedem" specimen examples/seed002_dsr_m0_30C.toml --out "$out/specimen_seed002"

# ---- DEM sweeps in the frequency domain
run simulate_cubic_gk 0 "$vedem" simulate examples/cubic_small_dsr_frequency_gk.toml --out "$out/simulate_cubic_gk"
run simulate_cubic_burgers 0 "$vedem" simulate examples/cubic_small_dsr_frequency_burgers.toml \
  --out "$out/simulate_cubic_burgers"
run simulate_seed002_10Hz_gk "$seed002_timeout" "$vedem" simulate examples/seed002_dsr_m0_30C_10Hz_gk.toml \
  --out "$out/simulate_seed002_10Hz_gk"
run simulate_seed002_10Hz_burgers "$seed002_timeout" "$vedem" simulate examples/seed002_dsr_m0_30C_10Hz_burgers.toml \
  --out "$out/simulate_seed002_10Hz_burgers"

# ---- the implicit core against the explicit practice: one 0.01 Hz DSR point at equal accuracy
# (0.05 deg, 0.1 % |G*|), CVODE at rtol = "auto" against explicit Verlet at mass_scale = "auto"
# (density scaling), the frequency-domain answer beside them; and a creep run against the
# closed-form Burgers compliance
for k in frequency cvode explicit; do
  run "peer_0p01Hz_$k" 0 "$vedem" simulate "examples/peer_500_0p01Hz_$k.toml" --out "$out/peer_0p01Hz_$k"
done
run creep_cubic_burgers 0 "$vedem" simulate examples/creep_cubic_burgers_cvode.toml --out "$out/creep_cubic_burgers"

# ---- real creep: the MSCR test (T 350) of lane 1 predicted from its sweeps alone, linear and
# extended (flow-memory) law, against the measured MSCR results of the same binder
run mscr_lane1 0 "$vedem" mscr --data "$lanes" --material ptf-lane-1 --measured data/tfhrc_ptf_mscr_lanes1-5.csv \
  --out "$out/mscr_lane1"

# ---- the index
wall=$(( $(date +%s) - t_start ))
{
  echo "# vedem main job"
  echo
  echo "Run $(date -u '+%Y-%m-%d %H:%M UTC') on $(nproc) cores by \`bash scripts/main-job.sh\`; $($vedem --version);"
  echo "wall time ${wall} s (build included). Each step's output is in its directory, its log in \`<step>.log\`."
  echo "Errors are those of seed 002: mean relative error of |G*| and of the phase angle (%), and the"
  echo "mean phase error (deg), against the data at their own temperatures."
  echo
  echo "| step | status | s | what |"
  echo "|---|---|---|---|"
  for r in "${rows[@]}"; do
    IFS='|' read -r name status dt <<<"$r"
    case $name in
      fit_lane1_auto) what="TFHRC PTF lane 1 (7 temperatures, 3 replicates at 58-82 C), GK, N by BIC" ;;
      fit_lane1_burgers) what="TFHRC PTF lane 1, Burgers" ;;
      fit_seed002_M-0_auto) what="seed 002 M-0 GK master curve at 30 C as data, GK, N by BIC" ;;
      fit_seed002_M-0_burgers) what="seed 002 M-0 GK master curve at 30 C as data, Burgers" ;;
      diagnose_lane1_burgers) what="TFHRC PTF lane 1: Burgers baseline (macro and DEM), named causes, extended law, error budget and gain" ;;
      verify) what="physics checks of this build against closed forms (vedem verify --quick)" ;;
      specimen_seed002) what="seed 002 random 3642-particle specimen and its assembled 9-element GK system" ;;
      simulate_cubic_gk) what="DSR sweep 0.01-1000 Hz, 148-particle cubic array, GK contacts, frequency domain" ;;
      simulate_cubic_burgers) what="same, Burgers contacts" ;;
      simulate_seed002_10Hz_gk) what="DSR at 10 Hz on the seed 002 specimen, GK contacts, frequency domain" ;;
      simulate_seed002_10Hz_burgers) what="same, Burgers contacts" ;;
      peer_0p01Hz_frequency) what="DSR at 0.01 Hz, 500-particle random specimen, GK contacts: the exact (frequency-domain) answer" ;;
      peer_0p01Hz_cvode) what="same point, CVODE at rtol = \"auto\" for 0.05 deg and 0.1 % |G*|" ;;
      peer_0p01Hz_explicit) what="same point, explicit Verlet with mass_scale = \"auto\" (density scaling) for the same target" ;;
      mscr_lane1) what="MSCR (T 350-19) of TFHRC lane 1 predicted from its sweeps, linear and flow-memory law, vs its measured R and Jnr (mscr_summary.png)" ;;
      creep_cubic_burgers) what="creep 1 kPa for 100 s, cubic array, Burgers contacts, CVODE rtol = \"auto\": J(t) against the closed-form Burgers compliance (results.png)" ;;
      *) what="" ;;
    esac
    echo "| [\`$name\`]($name/) | $status | $dt | $what |"
  done
  echo
  echo "## Headlines"
  echo
  for r in "${rows[@]}"; do
    IFS='|' read -r name status dt <<<"$r"
    log="$out/$name.log"
    [ -f "$log" ] || continue
    echo "### $name"
    echo
    echo '```'
    case $name in
      fit_*) grep -E "^vedem fit: [^f]|  model |  overall:|  replicates:|  note:" "$log" | grep -v "fitting " ;;
      diagnose_*) head -n 20 "$out/$name/report.md" 2>/dev/null || tail -n 5 "$log" ;;
      verify) grep -E "vedem verify" "$log" ;;
      specimen_*) grep -E "^vedem specimen|  system:|  state size|  system construction" "$log" ;;
      simulate_* | peer_*) grep -E "point [0-9]+/|results in|DEM / macro" "$log" ;;
      creep_*) grep -E "creep,|results in|DEM / macro|plots" "$log" ;;
      mscr_*) grep -E "^vedem mscr: ptf|  linear:|  extended:|  measured:|  named cause" "$log" ;;
    esac
    echo '```'
    echo
  done
  echo "## Files"
  echo
  echo "- \`fit_*/\`: material.toml (the material file, read by \`vedem curve --material\` and scenario"
  echo "  files), fit.json (errors per temperature and overall, shift factors, replicate findings, model"
  echo "  size choice, notes), fit_points.csv, master_curve.csv (data reduced to Tref with the model),"
  echo "  master_model.csv, master_Gstar.png, master_phase.png, black_diagram.png."
  echo "- \`diagnose_*/\`: diagnosis.json (baseline, ranked causes, extended law, gain), report.md,"
  echo "  extended_material.toml, points.csv, curves.csv and PNG plots (data vs baseline vs extended, residuals)."
  echo "- \`verify/\`: summary.json and verify.csv (each check's measured value and bound)."
  echo "- \`mscr_*/\`: mscr.json (predicted.linear/extended, measured, errors, diagnosis), report.md,"
  echo "  mscr_curve.csv, mscr_cycles.csv, mscr_summary.csv and the plots mscr_summary.png, mscr_strain_*.png."
  echo "- \`specimen_*/\`: specimen.txt, specimen.vtk, summary.json (\"system\": state size and split,"
  echo "  Jacobian nonzeros, assembly and RHS wall times)."
  echo "- \`simulate_*/\`: summary.json (per frequency: DEM and macro |G*| and phase, integrator, steps,"
  echo "  wall time), results.csv, results.png (DEM vs macro), particles.vtk (phase, displacement, stress)."
} >"$out/README.md"
say "done in ${wall} s: $out/README.md"
failed=0
for r in "${rows[@]}"; do
  case $r in *"|failed"*) failed=1 ;; esac
done
exit $failed
