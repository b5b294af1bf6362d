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
