"""Draw the README's pictures from the default run (walk, A+C, beta 2, leg 3, 100 s,
seed 0): a rendered frame of the creature and its footfall diagram.

    MUJOCO_GL=egl python docs/images/make.py        # or MUJOCO_GL=osmesa

Writes docs/images/walker.png and docs/images/footfall.png (deterministic: the same
run every time; the frame's pixels depend on the OpenGL driver).
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
FRAME_AT = 60.0                   # simulated second shown in the frame
SIZE = (800, 400)


def main() -> int:
    import numpy as np
    from PIL import Image

    import centipede
    from centipede import plots, video

    cfg = centipede.resolve()                              # the default run
    res = centipede.sim.run(cfg, frame_rate=1)             # one kept state per second
    at = int(np.argmin(np.abs(res.frames["t"] - FRAME_AT)))
    one = {k: v[at:at + 1] for k, v in res.frames.items()}
    img = next(video.render_frames(cfg, one, SIZE))
    Image.fromarray(img).save(HERE / "walker.png", optimize=True)
    s = res.summary
    cpd = abs(s["cpd_circ_mean"])
    sides = "in phase" if cpd < np.pi / 4 else ("in anti-phase" if cpd > 3 * np.pi / 4
                                                else "out of phase")
    plots.save_figure(plots.footfall_figure(
        res.timeseries, last=6.0,
        title=f"footfall of the default run, last 6 s: {s['pattern']} "
              f"(CPD {s['cpd_circ_mean']:+.2f} rad: left and right {sides})"),
        HERE / "footfall.png", dpi=80)
    print(f"wrote {HERE / 'walker.png'} and {HERE / 'footfall.png'} "
          f"({s['pattern']}, {s['distance']:.1f} units in {cfg.sim.duration:g} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
