#!/bin/bash
# The issue's fidelity switches on the medium grid's findings: the default body with
# N held after lift-off (controller.hold_force) and with category 4 as the original's
# code reads it (body.category4 = "code"), Exp. 1 and Exp. 3 on seeds 0-1 (816 runs a
# switch, about 20 min each on 2 cores here), then the findings of each store against the
# default's own seeds 0-1 (docs/reproduction/store.db) by seed_spread.py. Stores:
# calibration/probes/switch-hold-force.db, switch-category4-code.db; table:
# calibration/probes/switches_grid.txt. A rerun computes only what is missing.
set -e
cd "$(dirname "$0")/../.."
for sw in hold-force category4-code; do
  for exp in leg-length climb; do
    centipede sweep "$exp" --grid medium --trials 2 --workers "${WORKERS:-2}" --quiet \
      --config "bench/configs/$sw.toml" --store "calibration/probes/switch-$sw.db"
  done
done
python calibration/probes/seed_spread.py docs/reproduction/store.db \
  calibration/probes/switch-hold-force.db calibration/probes/switch-category4-code.db \
  > calibration/probes/switches_grid.txt
cat calibration/probes/switches_grid.txt
