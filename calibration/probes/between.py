"""The settings between two configs, as ``--set`` overrides for the probes: every numeric
field the two TOMLs give differently, interpolated geometrically (the calibrations'
ranges are log-scaled) at a fraction ``t`` from the first (0) to the second (1); a field
that is not a number (the foot's sensor, the solver) is the first's below t 0.5 and the
second's from 0.5 (a pair given after the line on a probe's command line wins: the
probes read ``--set`` pairs in order).

    python calibration/probes/between.py calibration/findings-pgs-trial12.toml \\
        calibration/findings-pgs-trial9.toml 0.5
    # -> physics.link_yaw_scale=0.6122... physics.leg_rot_scale=0.1158... (one line)

The line goes after a probe's ``--set`` with the first config as its ``--config``
(calibration/probes/between_12_9.sh runs leg_peak.py and direct_band.py so).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from centipede import config
from centipede.calibrate.space import flatten


def between(a: dict, b: dict, t: float) -> dict:
    """Flat ``name -> value`` of the fields that differ, at fraction ``t`` from a to b."""
    fa, fb = flatten(a), flatten(b)
    out = {}
    for k in sorted(set(fa) | set(fb)):
        va, vb = fa.get(k), fb.get(k)
        if va == vb:
            continue
        num = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (va, vb))
        if num and va > 0 and vb > 0:
            out[k] = math.exp((1 - t) * math.log(va) + t * math.log(vb))
        elif num:
            out[k] = (1 - t) * va + t * vb
        else:
            out[k] = va if t < 0.5 else vb
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("first", type=Path)
    p.add_argument("second", type=Path)
    p.add_argument("t", type=float, help="0 (the first) .. 1 (the second)")
    a = p.parse_args(argv)
    if not 0.0 <= a.t <= 1.0:
        print(f"error: t: must be in [0, 1], got {a.t}", file=sys.stderr)
        return 2
    for f in (a.first, a.second):
        if not f.exists():
            print(f"error: config: {f} does not exist", file=sys.stderr)
            return 2
    got = between(config.load_toml(a.first), config.load_toml(a.second), a.t)
    print(" ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}"
                   for k, v in got.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
