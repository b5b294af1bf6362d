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
    (["--body-model", "mass_points"], "body.model", "rigid, segments"),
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
