import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture(scope="session")
def short():
    """A short walking config (seconds matter in CI)."""
    from centipede import resolve
    return resolve(duration=4.0)
