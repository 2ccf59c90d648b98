#!/usr/bin/env bash
# The lowest co-contraction that stands 120 s with vestibular and visual feedback: a held-Σc²
# continuation of `stance-optimize joint --channels vestibular visual`, each level seeded from the
# previous level's 120-s stander (the first from the proprioceptive stander opt_joint_l1p2_seed1,
# Σc² 1.20), with the budget of the proprioceptive continuation (5 s × 15 + 20 s × 30 generations,
# λ = 20, seed 1). Resumable: rerun the same command (every stage is checkpointed in runs/ms).
# Usage: bench/campaign_multisensory.sh [LEVEL ...]   (default 1.0 0.8 0.6: the proprioceptive
# continuation stood 120 s at 1.2 and at no level below)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
OUT=${OUT:-runs/ms}
SEED=${SEED_PRESET:-models/presets/opt_joint_l1p2_seed1.yaml}
LEVELS=("${@:-1.0 0.8 0.6}")
mkdir -p "$OUT/presets"
for S in ${LEVELS[@]}; do
  L="ms$(echo "$S" | tr . p)"
  echo "== Σc² $S (label $L) seeded from $SEED  $(date -u +%H:%M:%S)  load $(cut -d' ' -f1-3 /proc/loadavg)"
  resume=()
  [ -e "$OUT/joint_${L}_stage0.pkl" ] && resume=(--resume)
  $PY -m stance_optimizer.cli joint --out "$OUT" --label "$L" --seed-preset "$SEED" --hold-norm "$S" \
    --stages 5 20 --stage-generations 15 30 --stage-sigmas 0.1 0.05 --validate-durations 60 120 \
    --validate-top 4 --preset-dir "$OUT/presets" --nthread 2 --seed 1 \
    --channels vestibular visual --channel-groups ankle_ext ankle_flex hip_ext hip_flex "${resume[@]}"
  P="$OUT/presets/opt_joint_${L}_seed1.yaml"
  if [ -e "$P" ]; then SEED="$P"; else echo "   no 120-s stander at Σc² $S: the next level keeps seed $SEED"; fi
done
$PY -m stance_optimizer.cli joint --report --out "$OUT"
