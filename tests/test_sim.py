"""The loop: determinism, batch independence, saved files, unstable runs, extremes."""

import json

import numpy as np
import pytest

from centipede import resolve, results, sim
from centipede.sim import TIMESERIES_KEYS


@pytest.mark.parametrize("scenario", ["walk", "climb"])
def test_same_seed_same_arrays_bit_for_bit(scenario):
    cfg = resolve(scenario=scenario, duration=4.0, leg_length=1.5 if scenario == "climb" else 3)
    a = sim.run(cfg)
    b = sim.run(cfg)
    for k in TIMESERIES_KEYS:
        assert np.array_equal(a.timeseries[k], b.timeseries[k]), k
    assert a.summary["distance"] == b.summary["distance"]
    c = sim.run(cfg.replace(sim={"seed": 1}))
    assert not np.array_equal(a.timeseries["phase_left"], c.timeseries["phase_left"])


def test_batch_equals_single_runs(short):
    cfgs = [short.replace(sim={"seed": s}, controller={"beta": b})
            for s, b in ((0, 2.0), (1, 0.5), (2, 3.0))]
    batch = sim.run_batch(cfgs, nthread=2)
    for cfg, r in zip(cfgs, batch):
        one = sim.run(cfg)
        for k in TIMESERIES_KEYS:
            assert np.array_equal(one.timeseries[k], r.timeseries[k]), k


def test_timeseries_shapes_and_summary_keys(short):
    r = sim.run(short)
    n, t = 12, short.sim.steps
    ts = r.timeseries
    assert ts["t"].shape == (t,)
    for k in ("phase_left", "phase_right", "foot_force_left", "foot_force_right"):
        assert ts[k].shape == (t, n)
    for k in ("segment_front", "segment_back"):
        assert ts[k].shape == (t, n, 3)
    for k in ("actuator_length_left", "actuator_length_right"):
        assert ts[k].shape == (t, n - 1)
    for k in ("pattern", "status", "distance", "height_gain", "ipd_mean", "ipd_std",
              "cpd_mean", "cpd_std", "undulation_mean", "segment_length_std", "seed",
              "duration", "physics_dt", "wall_s", "config"):
        assert k in r.summary
    assert r.summary["status"] == "ok"
    assert np.all(ts["foot_force_left"] >= 0) and ts["foot_force_left"].max() > 1


def test_tail_recording_matches_full(short):
    full = sim.run(short)
    tail = sim.run(short, record="tail")
    for k in TIMESERIES_KEYS:
        assert np.array_equal(full.timeseries[k][-200:], tail.timeseries[k]), k
    assert full.summary["pattern"] == tail.summary["pattern"]
    assert full.summary["ipd_std"] == tail.summary["ipd_std"]


def test_saved_files_load_without_pickle(short, tmp_path):
    r = sim.run(short)
    results.save_run(tmp_path, short, r.summary, r.timeseries)
    with np.load(tmp_path / "timeseries.npz", allow_pickle=False) as npz:
        assert set(npz.files) == set(TIMESERIES_KEYS)
    cfg, summary, ts = results.load_run(tmp_path)
    assert cfg == short
    assert summary == json.loads(json.dumps(r.summary))
    assert np.array_equal(ts["phase_left"], r.timeseries["phase_left"])


def test_unstable_run_is_reported_not_crashed(tmp_path, monkeypatch, capfd):
    monkeypatch.chdir(tmp_path)
    cfg = resolve(duration=20.0).replace(physics={"integrator": "euler", "damping_time": 0.0})
    r = sim.run(cfg)
    out, err = capfd.readouterr()
    assert out == "" and err == ""                   # MuJoCo's own warning printing is off
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
    s = r.summary
    assert s["status"] == "unstable" and s["reason"]
    assert s["pattern"] is None and s["distance"] is None
    assert s["simulated"] < 20.0
    assert len(r.timeseries["t"]) == round(s["simulated"] / 0.02)


EXTREMES = [dict(beta=0.0), dict(beta=3.1), dict(leg_length=1.0), dict(leg_length=8.75),
            dict(trunk_mass=0.06), dict(trunk_mass=3.78)]


@pytest.mark.parametrize("variant", ["A", "C", "A+C"])
def test_sweep_extremes_are_stable(variant):
    """Every extreme of the paper's walking sweeps runs 100 s with status ok."""
    cfgs = [resolve(variant=variant, **kw) for kw in EXTREMES]
    for kw, r in zip(EXTREMES, sim.run_batch(cfgs, nthread=2, record="tail")):
        assert r.summary["status"] == "ok", (kw, r.summary.get("reason"))
        assert r.summary["pattern"] is not None


def test_tail_recording_keeps_the_steps_before_an_early_stop():
    cfg = resolve(scenario="climb", incline=90.0, fold=0.0, duration=20.0)
    full = sim.run(cfg)
    tail = sim.run(cfg, record="tail")
    assert full.summary["status"] == tail.summary["status"] == "fell"
    n = len(tail.timeseries["t"])
    assert 0 < n <= 200
    for k in TIMESERIES_KEYS:
        assert np.array_equal(full.timeseries[k][-n:], tail.timeseries[k]), k
