#!/bin/bash
# physics.link_slide_scale on the medium grid's findings: trial 16 of the findings study
# with the passive axial spring between segments at 0.6
# (calibration/findings-pgs-trial16-slide0.6.toml), Exp. 1 and Exp. 3 on seeds 0-1 (816
# runs, about 25 min on 2 cores here), then its findings against trial 16's own seeds 0-1
# (docs/reproduction-findings-pgs-trial16/store.db) by seed_spread.py. Store:
# calibration/probes/findings-pgs-trial16-slide0.6.db; table: slide_grid.txt. A rerun
# computes only what is missing.
set -e
cd "$(dirname "$0")/../.."
for exp in leg-length climb; do
  centipede sweep "$exp" --grid medium --trials 2 --workers "${WORKERS:-2}" --quiet \
    --config calibration/findings-pgs-trial16-slide0.6.toml \
    --store calibration/probes/findings-pgs-trial16-slide0.6.db
done
python calibration/probes/seed_spread.py docs/reproduction-findings-pgs-trial16/store.db \
  calibration/probes/findings-pgs-trial16-slide0.6.db > calibration/probes/slide_grid.txt
cat calibration/probes/slide_grid.txt
