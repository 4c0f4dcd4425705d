#!/bin/bash
# The worked example of docs/design.md: the default terminal's Pareto front for
# the trumpet's spring stiffness and damper coefficient (64 entries of the
# train suite, 120 NSGA-II trials), with the full report, and the same search
# at two other hanger joint damping settings (front only). Then the fronts
# overlaid. About 25 min on one core of the 2-core machine.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${OUT:-benchmarks/results/design}
VARY=(--vary trumpet.spring.stiffness=2000:40000:log --vary trumpet.damper.coefficient=1125:180000:log)
COMMON=(--suite train --episodes 64 --trials 120 --population 20 --seed 0 --no-progress)
terminal-entry design "${VARY[@]}" "${COMMON[@]}" --map-points 9 --rigid-episodes 8 \
    --compare skyhook,balance,force-limit --tune-episodes 16 \
    --policy sb3:models/ppo_cv/TerminalEntry-v0_2/model.zip --out "$OUT/stiffness_damper" > /dev/null
for c in 1000 10000; do
  terminal-entry design "${VARY[@]}" "${COMMON[@]}" --set vehicle.joints.0.damping=$c \
      --map-points 0 --rigid-episodes 0 --compare none --out "$OUT/hanger_damping_$c" > /dev/null
done
python benchmarks/design_fronts.py "$OUT"
