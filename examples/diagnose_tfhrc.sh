#!/bin/sh
# Discrepancy analysis of the shipped TFHRC binders (data/tfhrc_ptf_binders_lanes1-5.csv: 5 lanes,
# 7 temperatures 10-82 C, 3 replicates at 58-82 C): for each lane, a Burgers and a GK baseline
# (Tref 46 C), the named causes, the extended law and its gain. Outputs in out/diagnose/laneN_MODEL/
# (diagnosis.json, report.md, points.csv, curves.csv, extended_material.toml, PNGs).
# Usage: examples/diagnose_tfhrc.sh [path/to/vedem] [lanes...]   (from the repository root)
set -e
VEDEM=${1:-build/vedem}
[ $# -gt 0 ] && shift
LANES=${*:-1 2 3 4 5}
for lane in $LANES; do
  for model in burgers gk; do
    out=out/diagnose/lane${lane}_${model}
    "$VEDEM" diagnose --data data/tfhrc_ptf_binders_lanes1-5.csv --material ptf-lane-$lane \
      --model $model --tref 46 --out "$out"
  done
done
# Lane 1 with the DEM baseline (examples/diagnose_dem_lane1.toml: small cubic array, frequency
# domain with inertia): the error budget and the Table 6-style gain table in report.md.
"$VEDEM" diagnose --data data/tfhrc_ptf_binders_lanes1-5.csv --material ptf-lane-1 --model burgers \
  --tref 46 --dem examples/diagnose_dem_lane1.toml --out out/diagnose_dem_lane1
