#!/usr/bin/env bash
# The main job: bootstrap .venv, run the live ROS 2 graph (plant + controller + recorder) with the
# shipped preset for 60 s of simulated time, then write the evaluation report of the recorded bag.
#   scripts/main.sh [--preset PATH] [--duration S] [--out DIR]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/bootstrap.sh"
PRESET="$ROOT/models/presets/default.yaml"
DURATION=60
OUT="$ROOT/runs/main-$(date -u +%Y%m%dT%H%M%SZ)"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --preset) PRESET="$2"; shift 2;;
    --duration) DURATION="$2"; shift 2;;
    --out) OUT="$2"; shift 2;;
    -h|--help) sed -n 2,4p "$0"; exit 0;;
    *) echo "unknown option $1" >&2; exit 2;;
  esac
done
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 90) + 5 ))}"
export MPLBACKEND=Agg
mkdir -p "$OUT"
echo "stance: live graph, preset $PRESET, ${DURATION} s, output $OUT (ROS_DOMAIN_ID=$ROS_DOMAIN_ID)"
"$ROOT/.venv/bin/stance-graph" --preset "$PRESET" --duration "$DURATION" --record "$OUT/bag"
"$ROOT/.venv/bin/stance-eval" report "$OUT/bag" --out "$OUT/report"
echo "stance: report in $OUT/report/report.md"
