#!/usr/bin/env bash
# Runs the main job's commands and the examples with one vedem binary into OUT, or compares two
# such output trees. Used to show that a refactoring leaves every output unchanged:
#   bash scripts/compare-outputs.sh run VEDEM_BINARY OUT      # OUT/<step>/, OUT/<step>.stdout, OUT/<step>.log (stderr)
#   bash scripts/compare-outputs.sh diff OUT_BEFORE OUT_AFTER # exit 0 when equal
# The diff compares every file but PNG images and stderr logs (progress lines): JSON by
# value with the fields that measure the machine (wall and CPU times, dates, load, memory,
# versions, host) removed, every other text file line by line with numbers printed by timers
# ("<n> s", "<n> ms") masked. Everything else must be equal to the printed digit.
set -uo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

run_all() {
  local vedem=$1 out=$2
  mkdir -p "$out"
  out=$(cd "$out" && pwd)
  local lanes="$root/data/tfhrc_ptf_binders_lanes1-5.csv"
  step() {
    local name=$1
    shift
    rm -rf "${out:?}/$name"
    echo "compare-outputs: $name" >&2
    "$@" >"$out/$name.stdout" 2>"$out/$name.log" || echo "compare-outputs: $name exited $?" >&2
  }
  step fit_lane1_auto "$vedem" fit --data "$lanes" --material ptf-lane-1 --model auto --out "$out/fit_lane1_auto"
  step fit_lane1_burgers "$vedem" fit --data "$lanes" --material ptf-lane-1 --model burgers --out "$out/fit_lane1_burgers"
  step fit_lane2_refine "$vedem" fit --data "$lanes" --material ptf-lane-2 --model gk --vertical-shift \
    --refine-shifts --out "$out/fit_lane2_refine"
  step fit_seed002_M-0_auto "$vedem" fit --data "$root/data/seed002_gk_params.csv" --material M-0 --tref 30 \
    --model auto --out "$out/fit_seed002_M-0_auto"
  step diagnose_lane1_burgers "$vedem" diagnose --data "$lanes" --material ptf-lane-1 --model burgers --tref 46 \
    --dem "$root/examples/diagnose_dem_lane1.toml" --out "$out/diagnose_lane1_burgers"
  step diagnose_lane3_gk "$vedem" diagnose --data "$lanes" --material ptf-lane-3 --model gk --tref 46 \
    --out "$out/diagnose_lane3_gk"
  step verify "$vedem" verify --quick --out "$out/verify"
  step specimen_seed002 "$vedem" specimen "$root/examples/seed002_dsr_m0_30C.toml" --out "$out/specimen_seed002"
  step specimen_cubic "$vedem" specimen "$root/examples/cubic_small_dsr.toml" --out "$out/specimen_cubic"
  step curve_m0 "$vedem" curve --material "$root/examples/materials/seed002_M-0_30C_gk.toml" \
    --freq-hz 0.01:100:21 --out "$out/curve_m0.csv"
  for s in cubic_small_dsr_frequency_gk cubic_small_dsr_frequency_burgers cubic_small_dsr \
           seed002_dsr_m0_30C_10Hz_gk seed002_dsr_m0_30C_10Hz_burgers; do
    step "simulate_$s" "$vedem" simulate "$root/examples/$s.toml" --out "$out/simulate_$s"
  done
}

diff_all() {
  python3 - "$1" "$2" <<'PY'
import csv, json, os, re, sys
a_root, b_root = sys.argv[1], sys.argv[2]
machine = re.compile(r"(wall|seconds|cpu|elapsed|date|timestamp|load|memory|rss|version|host|"
                     r"_time_s$|time_s$|^time$|started|finished_at|threads_limit|omp|^timings|assembly_s$|^rhs_s$|"
                     r"construction_s$|^solve_s$|setup_s$|packing_s$|tessellation_s$)", re.I)
timer = re.compile(r"\b\d+(\.\d+)?(e[-+]?\d+)?\s*(s|ms|min)\b")
# Absolute paths of the checkout that ran (its data/ and examples/ inputs) are masked too.
root_path = re.compile(r"[^\s\"',]*/(data|examples)/")
def mask(text, root):
    return root_path.sub(r"<ROOT>/\1/", text.replace(os.path.abspath(root), "<OUT>"))
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if not machine.search(k)}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
def text_lines(path, root, rel):
    # The output directory's own path is masked; CSV columns that measure the machine are dropped.
    text = mask(open(path, errors="replace").read(), root)
    lines = [timer.sub("<t>", l) for l in text.split("\n")]
    if rel.endswith(".csv") and lines and "," in lines[0]:
        rows = list(csv.reader(lines))
        keep = [i for i, h in enumerate(rows[0]) if not machine.search(h)] if rows and rows[0] else []
        lines = [",".join(r[i] for i in keep if i < len(r)) for r in rows]
    return lines
def files(root):
    out = set()
    for d, _, fs in os.walk(root):
        for f in fs:
            out.add(os.path.relpath(os.path.join(d, f), root))
    return out
fa, fb = files(a_root), files(b_root)
bad = 0
for f in sorted(fa ^ fb):
    print(f"only in {'before' if f in fa else 'after'}: {f}"); bad += 1
for f in sorted(fa & fb):
    if f.endswith((".png", ".log")):
        continue
    pa, pb = os.path.join(a_root, f), os.path.join(b_root, f)
    if f.endswith(".json"):
        ja = strip(json.loads(mask(open(pa).read(), a_root)))
        jb = strip(json.loads(mask(open(pb).read(), b_root)))
        if ja != jb:
            print(f"differs: {f}"); bad += 1
        continue
    la, lb = text_lines(pa, a_root, f), text_lines(pb, b_root, f)
    if la != lb:
        n = next((i for i, (x, y) in enumerate(zip(la, lb)) if x != y), min(len(la), len(lb)))
        print(f"differs: {f} (first at line {n + 1})"); bad += 1
print(f"compare-outputs: {len(fa & fb)} files compared, {bad} differ")
sys.exit(1 if bad else 0)
PY
}

case "${1:-}" in
  run) run_all "$2" "$3" ;;
  diff) diff_all "$2" "$3" ;;
  *) echo "usage: $0 run VEDEM OUT | diff BEFORE AFTER" >&2; exit 2 ;;
esac
