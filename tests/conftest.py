import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
# first import of mujoco through the package: without libEGL it disables rendering
# (video tests then fail with one line) instead of crashing every test module
from centipede.video import import_mujoco  # noqa: E402

import_mujoco()


@pytest.fixture(scope="session")
def short():
    """A short walking config (seconds matter in CI)."""
    from centipede import resolve
    return resolve(duration=4.0)


@pytest.fixture(scope="session")
def pole_contacts():
    """pole_contacts(cfg) -> (model, [(contact, is_foot), ...]): the contacts with the pole
    that MuJoCo makes in the last frame of a short climbing run of ``cfg``."""
    import mujoco

    from centipede import model, names, sim

    def contacts(cfg):
        res = sim.run(cfg, frame_rate=10)
        m, lay = model.build(cfg)
        d = mujoco.MjData(m)
        d.qpos[:] = res.frames["qpos"][-1]
        mujoco.mj_forward(m, d)
        feet = set(lay.foot_geom.ravel().tolist())
        pole = m.geom(names.POLE).id
        out = []
        for c in d.contact[:d.ncon]:
            mine = int(c.geom[0]) if int(c.geom[1]) == pole else int(c.geom[1])
            out.append((c, mine in feet, mine))
        return m, out
    return contacts
