"""The benchmark's plumbing (not its speed: speed targets live in `centipede bench`)."""

import json
import subprocess
import sys
from pathlib import Path

from centipede import bench, resolve

ROOT = Path(__file__).resolve().parents[1]


def test_bare_replay_follows_the_same_trajectory():
    for flat, body in [(f, m) for f in bench.SCENARIOS.values() for m in ("rigid", "segments", "mass_points")]:
        r = bench.bench_scenario(resolve({"body": {"model": body}}, duration=2.0, **flat),
                                 repeat=1, batch=2)
        assert r["replay_head_drift"] == 0.0
        assert r["overhead_ratio"] > 0 and r["realtime_factor"] > 0
        assert set(r["throughput_evals_per_s"]) == {"1", "2"}
        assert r["profile_us_per_step"]["step"] > 0


def test_bench_json_keys():
    p = subprocess.run([sys.executable, "-m", "centipede", "bench", "--json", "--repeat", "1",
                        "--duration", "1"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for name in ("walk", "climb"):
        for key in ("evaluation_wall_s", "bare_mj_step_wall_s", "overhead_ratio",
                    "realtime_factor", "physics_dt", "throughput_evals_per_s",
                    "speedup_2_workers"):
            assert key in out[name], (name, key)
    assert set(out["models"]) == {"rigid", "segments", "mass_points"}
    assert out["models"]["segments"]["walk"] == out["walk"]          # the default body
    seg = out["models"]["segments"]["walk"]
    assert seg["body_model"] == "segments" and seg["nv"] == 360
    assert seg["dominant_stage"] in bench.STAGES
    assert out["models"]["mass_points"]["walk"]["nv"] == 654


def test_bench_one_body_model():
    p = subprocess.run([sys.executable, "-m", "centipede", "bench", "--json", "--repeat", "1",
                        "--duration", "0.5", "--body-model", "segments"], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert set(out["models"]) == {"segments"}
    assert out["models"]["segments"]["walk"]["body_model"] == "segments"


def test_bench_a_config_times_its_body_and_physics():
    cfg = "configs/segments-calibrated.toml"
    p = subprocess.run([sys.executable, "-m", "centipede", "bench", "--json", "--repeat", "1",
                        "--duration", "0.5", "--config", cfg], capture_output=True,
                       text=True, timeout=300, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert set(out["models"]) == {"segments"} and out["config"] == cfg
    walk = out["models"]["segments"]["walk"]
    assert walk["body_model"] == "segments" and walk["nv"] == 360
