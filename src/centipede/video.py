"""Seeing a run: offscreen frames and ``run.mp4`` (MuJoCo's ``Renderer``), and the live
viewer (``mujoco.viewer`` with the controller stepping in real time).

Videos are rendered after the simulation from the states ``sim.run(cfg, frame_rate=FPS)``
keeps (``Result.frames``); nothing here touches the simulation loop. Each frame sets the
recorded ``qpos`` on a rendering copy of the run's model (same creature, plus a sky and,
climbing, a ground), recolours the feet in contact, points a camera that follows the
creature and stamps the simulated time in a corner.

Offscreen rendering needs an OpenGL backend without a display: EGL (libEGL + Mesa or a
GPU driver) or OSMesa. :func:`backend` picks one before the first frame: it respects
``MUJOCO_GL`` when set and otherwise tries EGL, then OSMesa (MuJoCo reads ``MUJOCO_GL``
when it is imported, so the chosen context class is handed to its ``Renderer``). Every
failure is a :class:`VideoError` whose message is one line that says how to fix it.

This module imports mujoco only inside functions: the package runs :func:`import_mujoco`
before anything else imports it, so that a ``MUJOCO_GL`` naming a backend whose library
is missing (which makes ``import mujoco`` itself crash) only disables rendering, and a
video request then says what to install.
"""

from __future__ import annotations

import ctypes
import importlib
import math
import os
import sys
import threading
import time
from pathlib import Path
from typing import Iterator

import numpy as np

from . import names
from .config import RunConfig

VIDEO = "run.mp4"
FPS = 30
DEFAULT_SIZE = (640, 480)
MAX_SIZE = (3840, 2160)
MIN_SIZE = 32
CONTACT_RGBA = (0.10, 0.85, 0.25, 1.0)     # a foot in contact (bright green)
INSTALL_HINT = ("install an offscreen OpenGL backend (Debian/Ubuntu: sudo apt-get install "
                "libegl1 libgl1-mesa-dri; or libosmesa6 and MUJOCO_GL=osmesa)")
_NOT_LIBRARY = ("PyOpenGL is already bound", "PYOPENGL_PLATFORM is")
_DISABLED = ("disable", "disabled", "off", "false", "0")
_DEFAULT = ("", "enable", "enabled", "on", "true", "1")


class VideoError(Exception):
    """Rendering or viewing cannot work here; the message is one line with the fix."""


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 200 else text[:197] + "..."


# ---- the OpenGL backend -------------------------------------------------------------

_BACKEND: str | None = None
_REQUESTED: str | None = None     # "MUJOCO_GL=x: why it cannot work", found at import
_LIBS = {"egl": (("libEGL.so.1", "libEGL.so"),
                 ("libOpenGL.so.0", "libGL.so.1", "libGL.so", "libGLESv2.so.2")),
         "osmesa": (("libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"),)}


def _libraries_problem(name: str) -> str:
    """Why PyOpenGL's ``name`` platform cannot load ("" if its libraries open)."""
    for alternatives in _LIBS.get(name, ()):
        for lib in alternatives:
            try:
                ctypes.CDLL(lib)
                break
            except OSError:
                continue
        else:
            return f"{alternatives[0]} not found"
    return ""


def import_mujoco() -> None:
    """Import mujoco; if MUJOCO_GL names egl or osmesa and its libraries are missing,
    import it with rendering disabled (instead of crashing) and remember why."""
    global _REQUESTED
    if "mujoco" in sys.modules:
        return
    raw = os.environ.get("MUJOCO_GL")
    want = (raw or "").strip().lower()
    why = _libraries_problem(want) if sys.platform.startswith("linux") else ""
    if not why:
        import mujoco  # noqa: F401
        return
    _REQUESTED = f"MUJOCO_GL={want}: {why}"
    os.environ["MUJOCO_GL"] = "disabled"
    try:
        import mujoco  # noqa: F401, F811
    finally:
        os.environ["MUJOCO_GL"] = raw


def _egl_devices() -> tuple[int, str]:
    """(number of EGL devices, why none), probed with ctypes so that PyOpenGL is not yet
    bound to EGL if it turns out to be unusable."""
    try:
        lib = ctypes.CDLL(_LIBS["egl"][0][0])
        lib.eglGetProcAddress.restype = ctypes.c_void_p
        lib.eglGetProcAddress.argtypes = [ctypes.c_char_p]
        addr = lib.eglGetProcAddress(b"eglQueryDevicesEXT")
        if not addr:
            return 0, "libEGL lacks EGL_EXT_device_enumeration"
        query = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.c_void_p,
                                 ctypes.POINTER(ctypes.c_int))(addr)
        n = ctypes.c_int(0)
        if not query(0, None, ctypes.byref(n)) or n.value < 1:
            return 0, "no EGL device (no GPU driver or Mesa's libgl1-mesa-dri)"
        return n.value, ""
    except (OSError, AttributeError) as exc:
        return 0, f"libEGL unusable ({_one_line(exc)})"


# PyOpenGL binds one platform class per process; the context APIs each class serves.
# PyOpenGL 3.x has one class per API; 4.x has one LinuxPlatform for both EGL and GLX
# (selected by the keys linux, egl, glx, x11, wayland, xwayland) and keeps OSMesa apart.
_PLATFORM_APIS = {"eglplatform": ("egl",), "glxplatform": ("glx",),
                  "osmesaplatform": ("osmesa",), "linuxplatform": ("egl", "glx")}


def platform_apis(class_name: str) -> tuple[str, ...]:
    """The context APIs a PyOpenGL platform class (by its name) can serve."""
    key = class_name.lower()
    return _PLATFORM_APIS.get(key, (key.removesuffix("platform"),))


def _available(name: str) -> str:
    """Why backend ``name`` cannot work ("" if it may)."""
    bound = sys.modules.get("OpenGL.platform")
    plat = getattr(bound, "PLATFORM", None) if bound is not None else None
    if plat is not None:
        apis = platform_apis(type(plat).__name__)
        if name not in apis:
            return (f"PyOpenGL is already bound to {'/'.join(apis)} in this process "
                    f"(set MUJOCO_GL={apis[0]}, or MUJOCO_GL={name} before starting)")
    else:
        chosen = os.environ.get("PYOPENGL_PLATFORM", "").strip().lower()
        if chosen and chosen != name:
            return f"PYOPENGL_PLATFORM is {chosen!r} (unset it, or set MUJOCO_GL={chosen})"
    return _libraries_problem(name) or (_egl_devices()[1] if name == "egl" else "")


def backend() -> str:
    """Choose and check the offscreen OpenGL backend once per process; its name."""
    global _BACKEND
    if _BACKEND is not None:
        return _BACKEND
    import mujoco
    from mujoco.rendering.classic import gl_context

    want = os.environ.get("MUJOCO_GL", "").strip().lower()
    if _REQUESTED and _REQUESTED.startswith(f"MUJOCO_GL={want}:"):
        raise VideoError(f"no offscreen OpenGL backend ({_REQUESTED}); {INSTALL_HINT}")
    if want in _DISABLED:
        raise VideoError(f"rendering is disabled (MUJOCO_GL={want}); unset MUJOCO_GL or "
                         "set MUJOCO_GL=egl")
    linux = sys.platform.startswith("linux")
    if want in _DEFAULT:
        candidates = ["egl", "osmesa"] if linux else [""]
    else:
        candidates = [want]
    failures = []
    for name in candidates:
        why = _available(name) if name in ("egl", "osmesa") else ""
        if why:
            failures.append(f"{name}: {why}")
            continue
        try:
            if name in ("egl", "osmesa"):
                os.environ["MUJOCO_GL"] = name
                cls = importlib.import_module(f"mujoco.{name}").GLContext
            else:
                cls = gl_context.GLContext
            ctx = cls(MIN_SIZE, MIN_SIZE)
            ctx.make_current()
            ctx.free()
        except Exception as exc:  # noqa: BLE001 - any backend failure is one line
            failures.append(f"{name or want or 'default'}: {_one_line(exc)}")
            if name in ("egl", "osmesa") and "OpenGL.platform" in sys.modules:
                break          # PyOpenGL is now bound to this platform for the process
            continue
        # the Renderer looks its context class up here at construction time
        gl_context.GLContext = cls
        mujoco.GLContext = cls
        _BACKEND = name or want or "default"
        return _BACKEND
    # the install hint only where a library may be missing, not for a process-state cause
    hint = any(not f.split(": ", 1)[-1].startswith(_NOT_LIBRARY) for f in failures)
    raise VideoError(f"no offscreen OpenGL backend ({'; '.join(failures)})"
                     + (f"; {INSTALL_HINT}" if hint else ""))


def parse_size(text: str | None) -> tuple[int, int]:
    """'WxH' -> (W, H); even numbers (H.264 needs them) within [32, 3840] x [32, 2160]."""
    if text is None:
        return DEFAULT_SIZE
    parts = text.lower().replace("×", "x").split("x")
    try:
        w, h = (int(p) for p in parts)
    except ValueError:
        w = h = -1
    if not (MIN_SIZE <= w <= MAX_SIZE[0] and MIN_SIZE <= h <= MAX_SIZE[1]
            and w % 2 == 0 and h % 2 == 0):
        raise VideoError(f"--video-size: must be WxH, even integers with W in [{MIN_SIZE}, "
                         f"{MAX_SIZE[0]}] and H in [{MIN_SIZE}, {MAX_SIZE[1]}]; got {text!r}")
    return w, h


# ---- rendering ------------------------------------------------------------------------

def render_model(cfg: RunConfig, size: tuple[int, int] = DEFAULT_SIZE):
    """The run's model dressed for pictures: a sky, soft headlight, an offscreen buffer of
    ``size``, and (climbing) a ground below the pole. Visual only: its qpos layout, and
    every physical element, are the run's."""
    import mujoco

    from . import model as model_mod
    spec = model_mod.build_spec(cfg)
    vis = spec.visual
    vis.global_.offwidth = max(size[0], vis.global_.offwidth)
    vis.global_.offheight = max(size[1], vis.global_.offheight)
    vis.quality.offsamples = 4            # antialiasing of the thin legs
    vis.quality.numslices = 12            # 3x faster than MuJoCo's 28 in software GL
    vis.quality.numstacks = 8
    vis.headlight.ambient = (0.35, 0.35, 0.35)
    vis.headlight.diffuse = (0.55, 0.55, 0.55)
    vis.headlight.specular = (0.1, 0.1, 0.1)
    spec.add_texture(name="video_sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, width=256, height=1536,
                     rgb1=(0.93, 0.96, 1.0), rgb2=(0.62, 0.72, 0.86))
    if cfg.scenario.climbing:
        spec.add_texture(name="video_ground", type=mujoco.mjtTexture.mjTEXTURE_2D,
                         builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, width=256, height=256,
                         rgb1=(0.82, 0.84, 0.80), rgb2=(0.72, 0.75, 0.70))
        spec.add_material(name="video_ground", textures=["", "video_ground"],
                          texrepeat=(1, 1), texuniform=True)
        pole = spec.geom(names.POLE)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, np.asarray(pole.quat, dtype=float))
        low = pole.pos[2] - float(np.abs(rot.reshape(3, 3)[2]) @ np.asarray(pole.size))
        spec.worldbody.add_geom(name="video_ground", type=mujoco.mjtGeom.mjGEOM_PLANE,
                                size=(0, 0, 1), pos=(0, 0, low), material="video_ground",
                                contype=0, conaffinity=0)
    return spec.compile()


def camera_view(cfg: RunConfig, fovy_deg: float = 45.0) -> tuple[float, float, float]:
    """(distance, azimuth, elevation) of the camera that follows the creature: walking,
    from its right side, a little behind and above; climbing, from beside the pole (off
    the face the trunk rides on, to the right) and a little below, so the pole runs up
    the picture. The distance fits the longer of body and leg span in the view."""
    body = cfg.body
    span = max(body.segments * body.pitch, body.width + 2 * max(body.leg_lengths))
    distance = 0.6 * span / math.tan(math.radians(fovy_deg) / 2) + 1.0
    if cfg.scenario.climbing:
        a = math.radians(cfg.scenario.incline)
        along = np.array([math.cos(a), 0.0, math.sin(a)])     # up the pole
        normal = np.array([-math.sin(a), 0.0, math.cos(a)])   # out of its top face
        offset = -0.3 * along - 0.6 * np.array([0.0, 1.0, 0.0]) + 0.75 * normal
    else:
        offset = np.array([-0.35, -0.85, 0.6])               # behind, right, above
    fwd = -offset / np.linalg.norm(offset)
    return (distance, math.degrees(math.atan2(fwd[1], fwd[0])),
            math.degrees(math.asin(fwd[2])))


class FrameRenderer:
    """Renders recorded states of one run's creature: ``frame(qpos, foot_force, t)``.

    The camera follows the mean position of the trunk segments (smoothed over ~0.5 s):
    walking, from the side, behind and above; climbing, from beside the pole and a little
    below, the pole running up the picture (:func:`camera_view`). Feet pressing on the
    world are green; the simulated time is in the top-left corner.
    """

    def __init__(self, cfg: RunConfig, size: tuple[int, int] = DEFAULT_SIZE):
        import mujoco

        from . import model as model_mod
        backend()
        self.cfg = cfg
        self.size = size
        self.model = render_model(cfg, size)
        self.data = mujoco.MjData(self.model)
        lay = model_mod.Layout.of(self.model, cfg.body.segments)
        self.feet = lay.foot_geom                                  # (N, 2) geom ids
        self.foot_rgba = self.model.geom_rgba[self.feet].copy()
        self.segments = lay.segment_body
        try:
            self.renderer = mujoco.Renderer(self.model, height=size[1], width=size[0])
        except Exception as exc:  # noqa: BLE001
            raise VideoError(f"cannot create the renderer ({_one_line(exc)}); "
                             f"{INSTALL_HINT}") from None
        self.camera = self._camera()
        self._lookat: np.ndarray | None = None
        self._t: float | None = None
        self._font = self._legend_font = None

    def _camera(self):
        import mujoco
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.distance, cam.azimuth, cam.elevation = camera_view(self.cfg,
                                                               self.model.vis.global_.fovy)
        return cam

    def _follow(self, t: float) -> None:
        centre = self.data.xpos[self.segments].mean(axis=0)
        if self._lookat is None or self._t is None or t < self._t:
            self._lookat = centre.copy()
        else:
            keep = math.exp(-(t - self._t) / 0.5)
            self._lookat = keep * self._lookat + (1.0 - keep) * centre
        self._t = t
        self.camera.lookat[:] = self._lookat

    def frame(self, qpos: np.ndarray, foot_force: np.ndarray, t: float) -> np.ndarray:
        """One (H, W, 3) uint8 picture of state ``qpos`` at time ``t``; foot_force
        (N, 2) marks the feet in contact (> 0)."""
        import mujoco
        m, d = self.model, self.data
        d.qpos[:] = qpos
        mujoco.mj_fwdPosition(m, d)
        rgba = self.foot_rgba.copy()
        rgba[np.asarray(foot_force) > 0] = CONTACT_RGBA
        m.geom_rgba[self.feet] = rgba
        self._follow(t)
        self.renderer.update_scene(d, camera=self.camera)
        img = self.renderer.render()
        return self._stamp(img, t)

    def _stamp(self, img: np.ndarray, t: float) -> np.ndarray:
        from PIL import Image, ImageDraw, ImageFont
        h = self.size[1]
        if self._font is None:
            self._font = ImageFont.load_default(size=max(12, h // 22))
            self._legend_font = ImageFont.load_default(size=max(10, h // 30))
        pic = Image.fromarray(img)
        draw = ImageDraw.Draw(pic, "RGBA")
        pad = max(4, h // 80)
        text = f"t = {t:.2f} s"
        box = draw.textbbox((2 * pad, 2 * pad), text, font=self._font)
        draw.rectangle((box[0] - pad, box[1] - pad, box[2] + pad, box[3] + pad),
                       fill=(0, 0, 0, 140))
        draw.text((2 * pad, 2 * pad), text, font=self._font, fill=(255, 255, 255, 255))
        legend = "foot in contact"
        lb = draw.textbbox((0, 0), legend, font=self._legend_font)
        th = lb[3] - lb[1]
        y = h - th - 3 * pad                        # top of the legend's text line
        x = 2 * pad + th + pad                      # the text, after a dot of its height
        draw.rectangle((pad, y - pad, x + lb[2] - lb[0] + pad, y + th + pad),
                       fill=(0, 0, 0, 140))
        green = tuple(int(255 * c) for c in CONTACT_RGBA[:3]) + (255,)
        draw.ellipse((2 * pad, y, 2 * pad + th, y + th), fill=green)
        draw.text((x, y - lb[1]), legend, font=self._legend_font, fill=(255, 255, 255, 255))
        return np.asarray(pic)

    def close(self) -> None:
        self.renderer.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def render_frames(cfg: RunConfig, frames: dict, size: tuple[int, int] = DEFAULT_SIZE
                  ) -> Iterator[np.ndarray]:
    """The pictures of ``Result.frames`` (``t``, ``qpos``, ``foot_force``), in order."""
    with FrameRenderer(cfg, size) as r:
        for t, q, f in zip(frames["t"], frames["qpos"], frames["foot_force"]):
            yield r.frame(q, f, float(t))


def write_video(cfg: RunConfig, frames: dict, path: str | Path,
                size: tuple[int, int] = DEFAULT_SIZE, fps: int = FPS) -> Path:
    """Render ``frames`` into an H.264 MP4 at ``fps``; written atomically, returns path."""
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401 - the bundled ffmpeg binary
    except ImportError as exc:
        raise VideoError(f"writing MP4 needs imageio and imageio-ffmpeg ({_one_line(exc)}); "
                         "pip install imageio imageio-ffmpeg") from None
    path = Path(path)
    tmp = path.with_name(path.stem + ".tmp" + path.suffix)
    writer = imageio.get_writer(tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                                pixelformat="yuv420p", macro_block_size=1, quality=5,
                                ffmpeg_log_level="error")
    try:
        for img in render_frames(cfg, frames, size):
            writer.append_data(img)
    except BaseException:
        writer.close()
        tmp.unlink(missing_ok=True)
        raise
    writer.close()
    os.replace(tmp, path)
    return path


def check(size_text: str | None) -> tuple[int, int]:
    """Validate a --video request before simulating: the size, the backend, the writer."""
    size = parse_size(size_text)
    backend()
    try:
        import imageio  # noqa: F401
        import imageio_ffmpeg
        imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError) as exc:
        raise VideoError(f"writing MP4 needs imageio and imageio-ffmpeg ({_one_line(exc)}); "
                         "pip install imageio imageio-ffmpeg") from None
    return size


# ---- the live viewer ------------------------------------------------------------------

class Live:
    """One simulation stepped a control step at a time on a plain MjData, with the same
    kernel and order as ``sim.run`` (reset and forward, then per step: sensors ->
    controller -> actuators, ``substeps`` mj_steps)."""

    def __init__(self, cfg: RunConfig, *, dressed: bool = False):
        """dressed: step :func:`render_model`'s copy (sky, ground; same dynamics)."""
        import mujoco

        from . import controller, sim
        from . import model as model_mod
        self.cfg = cfg
        if dressed:
            self.model = render_model(cfg)
            self.layout = model_mod.Layout.of(self.model, cfg.body.segments)
        else:
            self.model, self.layout = model_mod.build(cfg)
        self.data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, self.data)
        n = cfg.body.segments
        self._p = controller.params([cfg])
        self._geo = sim.geometry([cfg], self.layout)
        self._state = controller.initial_state([cfg.sim.seed], n, cfg.controller.window)
        lay = self.layout
        self._ix = sim.pack_indices(lay)
        self._rec = sim._Recorder(1, 1, n, "full").buf  # not written: row -1
        self._tick = sim._tick
        self.k = 0

    @property
    def time(self) -> float:
        return self.k * self.cfg.sim.control_dt

    def foot_force(self) -> np.ndarray:
        """(N, 2) contact-force magnitude of each foot, as the controller reads it."""
        return np.linalg.norm(self.layout.foot_forces(self.data.sensordata), axis=-1)

    def step(self) -> None:
        import mujoco
        s = self._state
        self._tick(self.k, -1, self.data.sensordata[None], self.data.ctrl[None], s.theta,
                   s.history, s.total, s.held, self._p, self._geo, self._ix, self._rec)
        mujoco.mj_step(self.model, self.data, nstep=self.cfg.substeps)
        self.k += 1


def _display_problem() -> str:
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                 or os.environ.get("WAYLAND_DISPLAY")):
        return ("no display (DISPLAY and WAYLAND_DISPLAY are unset): the viewer needs a "
                "graphical session; render offscreen instead with centipede run --video")
    try:
        import warnings

        import glfw
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ok = glfw.init()
    except Exception as exc:  # noqa: BLE001
        return f"cannot open a window ({_one_line(exc)}); try centipede run --video"
    if not ok:
        return ("cannot open a window on this display (GLFW failed to initialise); "
                "try centipede run --video")
    return ""


def view(cfg: RunConfig) -> float:
    """Open MuJoCo's viewer on the creature with its controller running live in real
    time, for ``cfg.sim.duration`` simulated seconds (then it holds the last state) or
    until the window is closed; returns the simulated time."""
    why = _display_problem()
    if why:
        raise VideoError(why)
    import mujoco
    try:
        import mujoco.viewer
    except Exception as exc:  # noqa: BLE001
        raise VideoError(f"cannot load mujoco.viewer ({_one_line(exc)})") from None
    live = Live(cfg, dressed=True)
    m, d = live.model, live.data
    feet, base = live.layout.foot_geom, m.geom_rgba[live.layout.foot_geom].copy()
    before = set(threading.enumerate())
    try:
        # the 3-D view gets the window; Tab and Shift+Tab show MuJoCo's panels
        handle = mujoco.viewer.launch_passive(m, d, show_left_ui=False, show_right_ui=False)
    except Exception as exc:  # noqa: BLE001
        raise VideoError(f"cannot open the viewer ({_one_line(exc)})") from None
    ui_threads = [t for t in threading.enumerate() if t not in before]
    with handle:
        with handle.lock():
            handle.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
            handle.cam.trackbodyid = int(live.layout.segment_body[cfg.body.segments // 2])
            (handle.cam.distance, handle.cam.azimuth,
             handle.cam.elevation) = camera_view(cfg, m.vis.global_.fovy)
        start = time.perf_counter()
        while handle.is_running():
            if live.k < cfg.sim.steps:
                with handle.lock():
                    live.step()
                    rgba = base.copy()
                    rgba[live.foot_force() > 0] = CONTACT_RGBA
                    m.geom_rgba[feet] = rgba
                handle.sync()
                ahead = start + live.time - time.perf_counter()
                if ahead > 0:
                    time.sleep(ahead)
            else:
                handle.sync()
                time.sleep(0.05)
    # let the viewer's thread tear its window down before the interpreter exits (exiting
    # under it crashes in GLX)
    for t in ui_threads:
        t.join(timeout=5.0)
    return live.time
