"""The command line: bad input gives one line and exit 2; runs write their files."""

import json
import subprocess
import sys

import mujoco
import numpy as np
import pytest


def cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "centipede", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


BAD = [
    (["--leg-length", "-1"], "body.leg_length", "[0.5, 12]"),
    (["--leg-length", "3,x"], "body.leg_length", "[0.5, 12]"),
    (["--leg-length", "1,2,3"], "body.leg_length", "(12)"),
    (["--segments", "0"], "body.segments", "[3, 64]"),
    (["--variant", "B"], "controller.variant", "A, C, A+C"),
    (["--beta", "nan"], "controller.beta", "[0, 10]"),
    (["--duration", "-5"], "sim.duration", "[0.02, 10000]"),
    (["--trunk-mass", "abc"], "body.trunk_mass", "number"),
    (["--body-model", "springs"], "body.model", "rigid, segments, mass_points"),
    (["--config", "/nonexistent/cfg.toml"], "--config", "not found"),
]


@pytest.mark.parametrize("args,field,allowed", BAD)
def test_bad_input_one_line_exit_2(args, field, allowed):
    p = cli("run", "--json", *args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert field in lines[0] and allowed in lines[0]
    assert "Traceback" not in p.stderr and p.stdout == ""


def test_malformed_and_unknown_toml(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[body\nsegments = 3\n")
    p = cli("run", "--config", str(bad))
    assert p.returncode == 2 and "malformed TOML" in p.stderr and len(p.stderr.splitlines()) == 1
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("[body]\nlegs = 3\n")
    p = cli("run", "--config", str(unknown))
    assert p.returncode == 2 and "body.legs" in p.stderr
    neg = tmp_path / "neg.toml"
    neg.write_text("[sim]\nduration = -1.0\n")
    p = cli("run", "--config", str(neg))
    assert p.returncode == 2 and "sim.duration" in p.stderr


def test_run_json_only_prints_and_writes_nothing(tmp_path):
    p = cli("run", "--json", "--duration", "2", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    s = json.loads(p.stdout)
    assert s["status"] == "ok" and s["duration"] == 2.0 and s["seed"] == 0
    assert list(tmp_path.iterdir()) == []


def test_run_writes_folder_and_flags_override_config(tmp_path):
    cfg = tmp_path / "c.toml"
    cfg.write_text('[controller]\nvariant = "C"\nbeta = 1.0\n[sim]\nduration = 3.0\n')
    out = tmp_path / "run"
    p = cli("run", "--config", str(cfg), "--beta", "2.5", "--seed", "3", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert "pattern" in p.stdout or "status" in p.stdout
    for f in ("summary.json", "timeseries.npz", "config.toml", "footfall.png",
              "phase_differences.png"):
        assert (out / f).is_file(), f
    s = json.loads((out / "summary.json").read_text())
    assert s["config"]["controller"] == {**s["config"]["controller"], "variant": "C",
                                         "beta": 2.5}
    assert s["seed"] == 3 and s["duration"] == 3.0
    with np.load(out / "timeseries.npz", allow_pickle=False) as npz:
        assert npz["phase_left"].shape == (150, 12)
    # the saved config reproduces the run exactly
    again = cli("run", "--config", str(out / "config.toml"), "--json")
    assert json.loads(again.stdout)["distance"] == s["distance"]


def test_per_segment_leg_lengths(tmp_path):
    legs = ",".join(["3"] * 3 + ["1"] * 3)
    p = cli("run", "--json", "--segments", "6", "--leg-length", legs, "--duration", "1")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["config"]["body"]["leg_length"] == [3.0] * 3 + [1.0] * 3


def test_export_mjcf_loads_and_steps(tmp_path):
    path = tmp_path / "m.xml"
    p = cli("export-mjcf", str(path), "--segments", "5", "--leg-length", "2")
    assert p.returncode == 0, p.stderr
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.nbody == 1 + 5 * 5 and m.opt.timestep == pytest.approx(0.02)
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, nstep=50)
    assert np.isfinite(d.qpos).all()


def test_help_lists_every_flag():
    p = cli("run", "--help")
    for flag in ("--scenario", "--variant", "--beta", "--leg-length", "--segments",
                 "--trunk-mass", "--duration", "--seed", "--config", "--out", "--json"):
        assert flag in p.stdout


# ---- outputs never silently replace another run --------------------------------------

def test_default_folder_names_the_config_and_refuses_another_run(tmp_path):
    short = ("--duration", "0.4")
    p = cli("run", *short, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    first, = (tmp_path / "runs").iterdir()
    assert first.name.startswith("walk_AC_beta2_leg3_seed0_")
    before = (first / "summary.json").read_bytes()
    # any other config (here the leg length) gets its own default folder
    p = cli("run", *short, "--leg-length", "6", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    names = sorted(d.name for d in (tmp_path / "runs").iterdir())
    assert len(names) == 2 and any(n.startswith("walk_AC_beta2_leg6_seed0_") for n in names)
    assert (first / "summary.json").read_bytes() == before
    # so does the same flags with a --config that changes the physics
    cfg = tmp_path / "stiff.toml"
    cfg.write_text("[physics]\npitch_scale = 2.0\n")
    p = cli("run", *short, "--config", str(cfg), cwd=tmp_path)
    assert p.returncode == 0 and len(list((tmp_path / "runs").iterdir())) == 3


def test_out_holding_a_different_run_is_refused_unless_force(tmp_path):
    out = tmp_path / "r"
    assert cli("run", "--duration", "0.4", "--out", str(out)).returncode == 0
    s0 = json.loads((out / "summary.json").read_text())
    (out / "run.mp4").write_bytes(b"the first run's video")
    p = cli("run", "--duration", "0.4", "--beta", "1", "--out", str(out))
    assert p.returncode == 2 and p.stdout == ""
    line, = p.stderr.strip().splitlines()
    assert "--out" in line and "different run" in line and "--force" in line
    assert "controller.beta 2.0 -> 1.0" in line
    assert json.loads((out / "summary.json").read_text()) == s0        # untouched
    assert (out / "run.mp4").read_bytes() == b"the first run's video"
    # the same run again is rewritten, and says so
    p = cli("run", "--duration", "0.4", "--out", str(out))
    assert p.returncode == 0 and "same run" in p.stdout
    assert json.loads((out / "summary.json").read_text())["distance"] == s0["distance"]
    # --force replaces the other run's files, its stale video included
    p = cli("run", "--duration", "0.4", "--beta", "1", "--out", str(out), "--force")
    assert p.returncode == 0, p.stderr
    assert json.loads((out / "summary.json").read_text())["config"]["controller"]["beta"] == 1
    assert not (out / "run.mp4").exists()


def test_out_with_run_files_but_no_config_is_refused(tmp_path):
    (tmp_path / "summary.json").write_text("{}")
    p = cli("run", "--json", "--duration", "0.4", "--out", str(tmp_path))
    assert p.returncode == 2 and "no config.toml" in p.stderr
    assert (tmp_path / "summary.json").read_text() == "{}"


def test_python_api_refuses_a_different_run(tmp_path):
    import centipede
    from centipede import results
    centipede.simulate(duration=0.4, out=tmp_path)
    with pytest.raises(results.OutputExists, match="different run"):
        centipede.simulate(duration=0.4, beta=1.0, out=tmp_path)
    centipede.simulate(duration=0.4, beta=1.0, out=tmp_path, force=True)
    assert json.loads((tmp_path / "summary.json").read_text())["config"]["controller"][
        "beta"] == 1.0
    assert results.VIDEO == centipede.video.VIDEO


# ---- flags that mean nothing for the scenario ----------------------------------------

@pytest.mark.parametrize("cmd", [("run", "--json"), ("export-mjcf", "x.xml")])
def test_incline_with_walk_is_an_error(cmd, tmp_path):
    p = cli(*cmd, "--incline", "45", cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == ""
    line, = p.stderr.strip().splitlines()
    assert "scenario.incline" in line and "walk" in line and "climb" in line
    assert list(tmp_path.iterdir()) == []


def test_incline_and_fold_need_climb_in_the_python_api():
    import centipede
    for kw in ({"incline": 45.0}, {"fold": 90.0}, {"scenario": "walk", "incline": 0.0}):
        with pytest.raises(centipede.ConfigError, match="no meaning for scenario walk"):
            centipede.resolve(**kw)
        with pytest.raises(centipede.ConfigError):
            centipede.simulate(duration=0.1, **kw)
    assert centipede.resolve(scenario="climb", incline=45.0, fold=90.0).scenario.fold == 90
    # a config that climbs takes them without repeating the scenario
    climb = centipede.resolve(scenario="climb")
    assert centipede.resolve(climb.to_dict(), incline=30.0).scenario.incline == 30
    with pytest.raises(centipede.ConfigError):
        centipede.resolve(climb.to_dict(), scenario="walk", incline=30.0)


# ---- the summary people read ---------------------------------------------------------

def test_fallen_climb_says_no_gait_measured(monkeypatch, capsys):
    from centipede import cli as cli_mod, resolve
    cfg = resolve(scenario="climb", duration=20.0)
    s = {"status": "fell", "reason": "lost the pole at t=13.50 s", "pattern": None,
         "distance": 1.5, "height_gain": 1.4, "speed": None, "ipd_mean": None,
         "ipd_std": None, "cpd_mean": None, "cpd_std": None, "undulation_mean": None,
         "segment_length_std": None, "ipd_circ_mean": None, "ipd_circ_r": None,
         "cpd_circ_mean": None, "cpd_circ_r": None, "feet_in_contact": None,
         "simulated": 13.5, "physics_dt": 0.02, "wall_s": 0.1}
    cli_mod._print_summary(s, cfg, [])
    out = capsys.readouterr().out
    assert "fell at t = 13.50 s: no gait measured" in out
    assert "- ±" not in out and "± -" not in out


# ---- weight and speed of the command itself ------------------------------------------

_PROBE = """
import sys
from centipede.cli import build_parser
try:
    build_parser().parse_args(sys.argv[1:])
except SystemExit:
    pass
heavy = sorted({m.split('.')[0] for m in sys.modules} & {'mujoco', 'numba', 'matplotlib',
               'numpy', 'dask', 'distributed', 'xarray', 'pandas', 'pyarrow', 'netCDF4', 'optuna',
               'warp', 'mujoco_warp', 'gymnasium'})
print('HEAVY=' + ','.join(heavy))
"""


@pytest.mark.parametrize("argv", [["--help"], ["run", "--help"], ["sweep", "--help"]])
def test_help_imports_nothing_heavy(argv):
    p = subprocess.run([sys.executable, "-c", _PROBE, *argv], capture_output=True,
                       text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().splitlines()[-1] == "HEAVY=", p.stdout[-300:]


def test_top_level_namespace_is_the_documented_api():
    import centipede
    assert set(centipede.__all__) == {
        "Body", "ConfigError", "Connection", "Controller", "Physics", "Result", "RunConfig",
        "Scenario", "Sim", "from_dict", "load_toml", "resolve", "run", "run_batch",
        "simulate"}
    for name in ("Any", "Mapping", "Path", "annotations"):
        assert not hasattr(centipede, name)
    for name in centipede.__all__:
        assert getattr(centipede, name) is not None
    assert callable(centipede.results.load_run) and centipede.sim.run is centipede.run


# ---- the sweep extra -----------------------------------------------------------------

_BLOCK = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {'dask', 'distributed', 'xarray', 'pandas', 'pyarrow',
                                  'netCDF4', 'tqdm'}:
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, Block())
from centipede.cli import main
sys.exit(main(sys.argv[1:]))
"""


def blocked(*args, cwd):
    return subprocess.run([sys.executable, "-c", _BLOCK, *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)


def test_core_commands_work_without_the_sweep_extra(tmp_path):
    p = blocked("run", "--duration", "0.4", "--out", "r", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "r" / "footfall.png").is_file()
    assert blocked("plot", "r", cwd=tmp_path).returncode == 0
    assert blocked("export-mjcf", "m.xml", cwd=tmp_path).returncode == 0


def test_sweep_status_reads_a_store_without_the_extra(tmp_path):
    p = cli("sweep", "mass", "--grid", "quick", "--variants", "A", "--duration", "0.2",
            "--workers", "1", "--quiet", "--store", "s.db", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    s = blocked("sweep-status", "--store", "s.db", "--json", cwd=tmp_path)
    assert s.returncode == 0, s.stderr
    assert json.loads(s.stdout) == {"total": 16, "done": 16, "failed": 0, "unstable": 0,
                                    "stale": 0}


@pytest.mark.parametrize("args", [
    ("sweep", "leg-length", "--store", "s.db"),
    ("sweep", "mass", "--quiet", "--store", "s.db"),
    ("reproduce", "--grid", "quick"),
    ("export", "--store", "s.db", "--format", "csv"),
    ("figure", "leg-length", "--store", "s.db"),
])
def test_sweep_commands_without_the_extra_say_what_to_install(args, tmp_path):
    (tmp_path / "s.db").write_bytes(b"")
    p = blocked(*args, cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == "", p.stderr
    line, = p.stderr.strip().splitlines()
    assert line.startswith(f"centipede {args[0]}: error: needs the sweep extra")
    assert "pip install 'centipede[sweep]'" in line
    assert {f.name for f in tmp_path.iterdir()} == {"s.db"}


@pytest.mark.parametrize("args,flag", [
    (("bench", "--scaling", "--repeat", "2"), "--repeat"),
    (("bench", "--gym", "--body-model", "segments"), "--body-model"),
    (("bench", "--scaling", "--config", "c.toml"), "--config"),
    (("sweep", "mass", "--dask", "tcp://127.0.0.1:1", "--workers", "2", "--store", "s.db"),
     "--workers"),
    (("reproduce", "--dask", "tcp://127.0.0.1:1", "--workers", "2"), "--workers"),
])
def test_flags_without_meaning_for_the_mode_are_errors(args, flag, tmp_path):
    p = cli(*args, cwd=tmp_path)
    assert p.returncode == 2 and p.stdout == ""
    line, = p.stderr.strip().splitlines()
    assert f"{flag}: has no meaning with" in line
    assert list(tmp_path.iterdir()) == []
