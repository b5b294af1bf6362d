#!/bin/bash
# The mass_points body on the medium grid's findings: Exp. 1 and Exp. 3 on one trial
# (seed 0; 408 runs, the body runs at ~4-6x real time, so about 70 min on 2 cores here),
# then the findings of its store by seed_spread.py next to the segments body with the
# table's physics (docs/reproduction-segments/store.db, also one trial). Store:
# calibration/probes/mass-points-grid.db; table: mass_points_grid.txt. A rerun computes
# only what is missing (TRIALS=3 goes on to seeds 1-2).
set -e
cd "$(dirname "$0")/../.."
for exp in leg-length climb; do
  centipede sweep "$exp" --grid medium --trials "${TRIALS:-1}" --workers "${WORKERS:-2}" \
    --quiet --config configs/mass-points.toml --store calibration/probes/mass-points-grid.db
done
python calibration/probes/seed_spread.py docs/reproduction-segments/store.db \
  calibration/probes/mass-points-grid.db > calibration/probes/mass_points_grid.txt
cat calibration/probes/mass_points_grid.txt
