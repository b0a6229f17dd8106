#!/usr/bin/env bash
# The gait-lab pipeline on OpenSim's Gait2392 example (docs/gait-lab.md), as a user runs it:
# the subject scaled from the static trial (its markers placed on it), inverse kinematics of
# the walk, inverse dynamics with the measured ground reactions, and the comparison of the
# hip, knee and ankle moments with OpenSim's own inverse dynamics (a figure).
# Usage: scripts/gait2392_pipeline.sh [OUT_DIR] [SOMA_BIN]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/target/gait2392}"
soma="${2:-$root/target/debug/soma}"
data="$root/tests/data/opensim-models/Gait2392_Simbody"
py="${SOMA_PYTHON:-$root/.venv/bin/python}"
mkdir -p "$out"
"$soma" generate --static "$data/subject01_static.trc" --marker-set gait2392 --mass 72.6 \
  --start 1 --end 2 --placed-markers "$out/subject-markers.toml" -o "$out/subject.toml"
"$soma" ik "$data/subject01_walk1.trc" --marker-set "$out/subject-markers.toml" \
  --model "$out/subject.toml" --start 0.5 --end 2.5 -o "$out/walk1.mot" --errors "$out/ik_errors.csv"
"$soma" inverse "$out/subject.toml" --motion "$out/walk1.mot" \
  --external-loads "$data/subject01_walk1_grf.xml" --per-kg -o "$out/moments.csv"
"$py" "$root/scripts/gait2392_id_compare.py" "$out/walk1.mot" --model "$out/subject.toml" \
  --soma "$soma" --out "${GAIT_FIGURE:-$out/gait2392-pipeline.png}" \
  --title "Gait2392 walk, soma end to end: static scaling, soma ik, soma inverse with the measured loads"
