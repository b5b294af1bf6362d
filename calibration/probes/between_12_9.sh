#!/bin/bash
# The settings between the findings study's trial 12 (16 findings on seed 0, fastest legs
# 7.5) and trial 9 (the only trial holding finding 1.3, A's direct waves too broad), with
# the foot's pressure sensor, on leg_peak.py's conditions (seeds 0-1). Run from the repo
# root: bash calibration/probes/between_12_9.sh; then python calibration/probes/leg_peak.py table
set -e
cd "$(dirname "$0")/../.."
A=calibration/findings-pgs-trial12.toml
B=calibration/findings-pgs-trial9.toml
nice python calibration/probes/leg_peak.py run --label trial12+pressure+legrot0.08 --config $A \
    --set body.foot_sensor=pressure physics.leg_rot_scale=0.08
for t in 0.25 0.5 0.75; do
    nice python calibration/probes/leg_peak.py run --label "12to9-t$t+pressure" --config $A \
        --set $(python calibration/probes/between.py $A $B $t) body.foot_sensor=pressure
done
