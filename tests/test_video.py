"""Seeing a run: rendered frames, run.mp4, `centipede plot` and `centipede view`."""

import os
import subprocess
import sys

import numpy as np
import pytest

from centipede import cli, resolve, sim, video

SMALL = (320, 240)


def run_cli(*args, env=None, cwd=None):
    return subprocess.run([sys.executable, "-m", "centipede", *args], capture_output=True,
                          text=True, timeout=120, env=env, cwd=cwd)


def one_line_error(p, *needles):
    assert p.returncode == 2, (p.stdout, p.stderr)
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert "Traceback" not in p.stderr
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def walk_frames():
    cfg = resolve(duration=1.0)
    return cfg, sim.run(cfg, frame_rate=video.FPS).frames


@pytest.mark.parametrize("scenario", ["walk", "climb"])
def test_rendered_frame_is_not_blank(scenario):
    cfg = (resolve(duration=1.0) if scenario == "walk"
           else resolve(duration=1.0, scenario="climb", incline=90, leg_length=1.5))
    fr = sim.run(cfg, frame_rate=video.FPS).frames
    with video.FrameRenderer(cfg, SMALL) as r:
        img = r.frame(fr["qpos"][-1], fr["foot_force"][-1], float(fr["t"][-1]))
    assert img.shape == (SMALL[1], SMALL[0], 3) and img.dtype == np.uint8
    assert img.std() > 10.0                                    # not one flat colour
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 200    # shading, creature, text
    # the creature is in the picture: the trunk's orange is there
    r_, g, b = (img[..., i].astype(int) for i in range(3))
    assert ((r_ > g + 40) & (g > b + 20)).sum() > 50


def test_feet_in_contact_are_coloured(walk_frames):
    cfg, fr = walk_frames
    q, t = fr["qpos"][-1], float(fr["t"][-1])
    with video.FrameRenderer(cfg, SMALL) as r:
        off = r.frame(q, np.zeros_like(fr["foot_force"][-1]), t)
        on = r.frame(q, np.ones_like(fr["foot_force"][-1]), t)
    changed = np.any(off != on, axis=-1)
    assert changed.sum() > 20
    g = on[changed].astype(int)
    assert (g[:, 1] > g[:, 0] + 60).mean() > 0.5               # the changed pixels are green


def test_5s_run_video_has_150_frames(tmp_path):
    import imageio.v2 as imageio
    out = tmp_path / "run"
    p = run_cli("run", "--duration", "5", "--out", str(out), "--video", "--video-size",
                "320x240")
    assert p.returncode == 0, p.stderr
    path = out / video.VIDEO
    assert path.is_file() and "run.mp4" in p.stdout
    reader = imageio.get_reader(path)
    meta = reader.get_meta_data()
    frames = [f for f in reader]
    reader.close()
    assert len(frames) == 150 == 5 * video.FPS
    assert meta["fps"] == pytest.approx(30) and frames[0].shape == (240, 320, 3)
    assert all(f.std() > 10 for f in frames[::30])
    for f in ("footfall.png", "phase_differences.png"):
        assert (out / f).is_file()


def test_plot_redraws_a_saved_run_without_simulating(tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"
    assert cli.main(["run", "--duration", "3", "--out", str(out)]) == 0
    for f in ("footfall.png", "phase_differences.png"):
        (out / f).unlink()

    def no_sim(*a, **k):
        raise AssertionError("centipede plot simulated")

    import mujoco.batch
    monkeypatch.setattr(sim, "run", no_sim)
    monkeypatch.setattr(sim, "run_batch", no_sim)
    monkeypatch.setattr(mujoco.batch, "Batch", no_sim)
    capsys.readouterr()
    assert cli.main(["plot", str(out)]) == 0
    for f in ("footfall.png", "phase_differences.png"):
        assert (out / f).stat().st_size > 5000, f
    assert "footfall.png" in capsys.readouterr().out


def test_plot_bad_folder_is_one_line(tmp_path):
    one_line_error(run_cli("plot", str(tmp_path / "nope")), "DIR", "not a saved run")
    (tmp_path / "summary.json").write_text("{}")
    (tmp_path / "config.toml").write_text("")
    (tmp_path / "timeseries.npz").write_bytes(b"not a zip")
    one_line_error(run_cli("plot", str(tmp_path)), "DIR", "cannot read")


def test_view_without_display_exits_2_with_one_line():
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    if not sys.platform.startswith("linux"):
        pytest.skip("display detection by environment is Linux's")
    one_line_error(run_cli("view", "--duration", "1", env=env), "no display", "--video")


@pytest.mark.parametrize("dressed", [False, True])
def test_live_loop_matches_the_batch_run(dressed):
    """`centipede view` steps this loop (on the dressed model, with sky and ground); it is
    the simulation `centipede run` makes, bit for bit."""
    cfg = resolve(duration=1.0, scenario="climb", incline=90, leg_length=1.5)
    ref = sim.run(cfg, frame_rate=1.0 / cfg.sim.control_dt).frames["qpos"]
    live = video.Live(cfg, dressed=dressed)
    got = []
    for _ in range(cfg.sim.steps):
        got.append(live.data.qpos.copy())
        live.step()
    np.testing.assert_array_equal(np.array(got), ref)


def test_bad_video_requests_fail_before_simulating(tmp_path):
    one_line_error(run_cli("run", "--video-size", "641x480", "--out", str(tmp_path / "a")),
                   "--video-size", "even")
    one_line_error(run_cli("run", "--video-size", "big", "--out", str(tmp_path / "a")),
                   "--video-size")
    one_line_error(run_cli("run", "--json", "--video"), "--video", "--out")
    env = {**os.environ, "MUJOCO_GL": "disabled"}
    one_line_error(run_cli("run", "--video", "--out", str(tmp_path / "b"), env=env),
                   "MUJOCO_GL")
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def test_missing_backend_is_one_line_with_the_install_hint(monkeypatch):
    monkeypatch.setattr(video, "_BACKEND", None)
    monkeypatch.setattr(video, "_available", lambda name: f"lib{name} not found")
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    with pytest.raises(video.VideoError) as err:
        video.backend()
    msg = str(err.value)
    assert "\n" not in msg and "apt-get install libegl1" in msg
    if sys.platform.startswith("linux"):
        assert "egl: libegl not found" in msg and "osmesa: libosmesa not found" in msg


def test_help_names_the_new_flags():
    p = run_cli("run", "--help")
    assert "--video" in p.stdout and "--video-size" in p.stdout
    p = run_cli("view", "--help")
    for flag in ("--variant", "--beta", "--leg-length", "--duration", "--seed", "--scenario"):
        assert flag in p.stdout
    assert "DIR" in run_cli("plot", "--help").stdout


@pytest.mark.parametrize("cls, apis", [
    ("EGLPlatform", ("egl",)), ("GLXPlatform", ("glx",)),          # PyOpenGL 3.x
    ("OSMesaPlatform", ("osmesa",)),                                # 3.x and 4.x
    ("LinuxPlatform", ("egl", "glx")),                              # 4.x: EGL and GLX
    ("DarwinPlatform", ("darwin",))])
def test_pyopengl_platform_classes_of_3_and_4(cls, apis):
    assert video.platform_apis(cls) == apis


def test_bound_platform_decides_what_can_render(monkeypatch):
    """A process whose PyOpenGL is bound to a platform can render only what it serves."""
    import types
    for cls, ok, bad in (("LinuxPlatform", "egl", "osmesa"), ("EGLPlatform", "egl", "osmesa"),
                         ("OSMesaPlatform", "osmesa", "egl")):
        fake = types.SimpleNamespace(PLATFORM=type(cls, (), {})())
        monkeypatch.setitem(sys.modules, "OpenGL.platform", fake)
        monkeypatch.setattr(video, "_libraries_problem", lambda name: "")
        monkeypatch.setattr(video, "_egl_devices", lambda: (1, ""))
        assert video._available(ok) == ""
        assert "already bound" in video._available(bad)


@pytest.mark.parametrize("gl", ["egl", "osmesa", None])
def test_each_backend_renders_or_names_the_cause(tmp_path, gl):
    """MUJOCO_GL=egl / osmesa / unset each render, or fail with one line naming why; where
    the backend's libraries are installed it must render."""
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    if gl:
        env["MUJOCO_GL"] = gl
    out = tmp_path / "v"
    p = run_cli("run", "--duration", "0.5", "--out", str(out), "--video-size", "64x48",
                env=env)
    libs_ok = (video._libraries_problem(gl or "egl") == ""
               and (gl == "osmesa" or video._egl_devices()[1] == ""))
    if p.returncode == 0:
        assert (out / video.VIDEO).is_file()
    else:
        line = one_line_error(p, "OpenGL")
        assert "already bound" not in line, line
        assert not libs_ok, f"the {gl or 'default'} backend's libraries are here: {line}"
