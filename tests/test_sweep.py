"""Experiments 1-4 as sweeps: grids, store, resume after kill -9, crashed workers, dask,
export, figures, findings and the reproduction report. Runs are seconds long here."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from centipede import classify
from centipede.sweep import EXPERIMENTS, data, engine, figures, report
from centipede.sweep.experiments import BETAS
from centipede.sweep.store import Store, pack_arrays, unpack_arrays

pytestmark = pytest.mark.timeout(300)


def cli(*args, cwd=None, timeout=240):
    return subprocess.run([sys.executable, "-m", "centipede", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout)


def _rows(db, experiment=None):
    with Store(db, create=False) as st:
        return {r["key"]: r for r in st.rows(experiment)}


# --- grids ----------------------------------------------------------------------------

def test_grids_follow_spec_section_7():
    leg, mass, climb, mixed = (EXPERIMENTS[n] for n in ("leg-length", "mass", "climb", "mixed"))
    assert leg.values[0] == 1.0 and leg.values[-1] == 8.75 and len(leg.values) == 32
    assert mass.values[0] == 0.06 and mass.values[-1] == 3.78 and len(mass.values) == 32
    assert climb.values == tuple(3.0 * k for k in range(32)) and climb.climbing
    assert BETAS[0] == 0.0 and BETAS[-1] == 3.1 and BETAS[3] == 0.3 and len(BETAS) == 32
    for exp in (leg, mass, climb):
        full = exp.spec("full")
        assert full.shape == (3, 32, 32, 10) and full.size == 30720
        medium, quick = exp.spec("medium"), exp.spec("quick")
        assert 8 <= len(medium.values) <= 9 and len(medium.betas) == 8 and medium.trials == 3
        # quick ⊂ medium ⊂ full: a bigger grid reuses the smaller one's runs
        assert set(quick.values) <= set(medium.values) and set(quick.betas) <= set(medium.betas)
        assert {0.0, 3.1} <= set(medium.betas)
    assert 1.5 in leg.spec("quick").values          # the climbing body walking (SPEC §8)
    runs = {r.value: r for r in mixed.spec("quick").runs()}
    assert runs["mixed"].config.body.leg_lengths == (1.0,) * 11 + (3.0,) * 11
    assert runs["mixed"].halves == {"back": (0, 11), "front": (11, 22)}
    assert runs["back"].config.body.segments == runs["front"].config.body.segments == 11
    assert {r.config.controller.variant for r in runs.values()} == {"A+C"}
    assert {r.config.controller.beta for r in runs.values()} == {3.0}
    c = climb.spec("quick", duration=5).runs()[0].config
    assert c.scenario.name == "climb" and c.body.leg_length == 1.5 and c.sim.duration == 5


def test_run_keys_are_config_hashes_and_distinct():
    runs = EXPERIMENTS["leg-length"].spec("quick", trials=2).runs()
    assert len({r.key for r in runs}) == len(runs)
    assert all(r.key == r.config.key() for r in runs)
    assert {r.config.sim.seed for r in runs} == {0, 1}


def test_a_parameter_added_later_keeps_stored_keys():
    """Keys of runs stored before physics.pole_* existed (pinned from commit 04b8206)
    still match at its default, so resuming such a store recomputes nothing; a
    non-default value is a different run."""
    from centipede import load_toml, resolve
    rigid = {"body": {"model": "rigid"}}        # the default body then
    assert resolve(rigid).key() == "b1e5cc24aac6d84dcd30f293b99f6ff5"
    climb = resolve(rigid, scenario="climb", variant="C", beta=2.5, leg_length=1.5, seed=3)
    assert climb.key() == "e24db45910e86e135bbf554ebe4671b7"
    assert climb.replace(physics={"pole_dampratio": 3.0}).key() != climb.key()
    # the segments body became the default with its calibrated physics: its runs keep
    # the keys they had under configs/segments-calibrated.toml (pinned from cdea839), so
    # docs/reproduction/'s store, computed from that file, is the default's
    assert resolve().key() == "d5262b065e0aa69933dcb2f268ca7f94"
    cal = load_toml(Path(__file__).resolve().parents[1] / "configs" / "segments-calibrated.toml")
    assert resolve(cal).key() == resolve().key()


def test_store_loads_without_pickle(tmp_path):
    arrays = {"t": np.arange(3.0), "x": np.ones((3, 2))}
    assert np.array_equal(unpack_arrays(pack_arrays(arrays))["x"], arrays["x"])
    import io
    buf = io.BytesIO()
    np.savez(buf, evil=np.array([object()], dtype=object))
    with pytest.raises(ValueError):
        unpack_arrays(buf.getvalue())
    with pytest.raises(Exception):
        Store(tmp_path / "missing.db", create=False)
    (tmp_path / "junk.db").write_bytes(b"not a database" * 100)
    with pytest.raises(Exception, match="not a centipede store"):
        Store(tmp_path / "junk.db")


# --- sweep, status, export, figure through the CLI --------------------------------------

def test_quick_sweep_status_export_figure(tmp_path):
    db = tmp_path / "m.db"
    args = ("sweep", "mass", "--grid", "quick", "--variants", "A,C", "--duration", "2",
            "--workers", "2", "--store", str(db))
    p = cli(*args)
    assert p.returncode == 0, p.stderr
    assert "run/s" in p.stderr and "32/32" in p.stderr          # tqdm: rate and count
    assert "32 runs, 32 finished" in p.stdout
    s = cli("sweep-status", "--store", str(db), "--json")
    assert s.returncode == 0, s.stderr
    assert json.loads(s.stdout) == {"total": 32, "done": 32, "failed": 0, "unstable": 0,
                                    "stale": 0}

    before = _rows(db)
    again = cli(*args)                                           # resume: nothing to do
    assert again.returncode == 0 and "computed 0" in again.stdout
    assert _rows(db) == before

    ds = data.load_dataset(db, "mass")
    assert ds["distance"].dims == ("variant", "beta", "trunk_mass", "trial")
    assert ds.sizes == {"variant": 2, "beta": 4, "trunk_mass": 4, "trial": 1}
    assert np.isfinite(ds["distance"].values).all()
    assert set(np.unique(ds["status"].values)) == {"ok"}
    assert np.isfinite(ds["cpd_circ_mean"].values).all()        # people's statistics too
    assert (ds["feet_in_contact"].values >= 0).all() and ds.attrs["base_config"] == "{}"

    import pandas as pd
    import xarray as xr
    for fmt, ext in (("csv", "csv"), ("parquet", "parquet"), ("netcdf", "nc")):
        out = tmp_path / f"m.{ext}"
        e = cli("export", "--store", str(db), "--format", fmt, "--out", str(out))
        assert e.returncode == 0, e.stderr
        if fmt == "netcdf":
            with xr.open_dataset(out, group="mass") as nc:
                assert nc.sizes == ds.sizes
                assert np.array_equal(nc["distance"].values, ds["distance"].values)
                assert list(nc["variant"].values) == ["A", "C"]
        else:
            df = pd.read_csv(out) if fmt == "csv" else pd.read_parquet(out)
            assert len(df) == 32 and {"variant", "beta", "trunk_mass", "trial", "key",
                                      "status", "pattern", "distance"} <= set(df.columns)
            assert sorted(df["key"]) == sorted(before)
    f = cli("figure", "mass", "--store", str(db), "--out", str(tmp_path / "fig.png"))
    assert f.returncode == 0, f.stderr
    import matplotlib.image as mpimg
    img = mpimg.imread(tmp_path / "fig.png")
    assert img.shape[0] > 400 and img.shape[1] > 600 and img.std() > 0.05


BAD = [
    (("sweep", "nope"), "experiment", "leg-length"),
    (("sweep", "mass", "--grid", "huge"), "--grid", "quick"),
    (("sweep", "mass", "--variants", "A,B"), "--variants", "A, C, A+C"),
    (("sweep", "mass", "--workers", "0"), "--workers", "integer"),
    (("sweep", "mass", "--trials", "x"), "--trials", "integer"),
    (("sweep", "mass", "--duration", "-1"), "--duration", "[0.02, 10000]"),
    (("sweep-status", "--store", "/nonexistent/s.db"), "--store", "no store"),
    (("export", "--store", "s.db", "--format", "xls"), "--format", "csv"),
    (("figure", "climb", "--store", "/nonexistent/s.db"), "--store", "no store"),
    (("reproduce", "--grid", "big"), "--grid", "medium"),
]


@pytest.mark.parametrize("args,flag,allowed", BAD)
def test_bad_input_one_line_exit_2(args, flag, allowed, tmp_path):
    p = cli(*args, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0] and allowed in lines[0], p.stderr
    assert "Traceback" not in p.stderr


def test_unstable_runs_are_stored_as_such(tmp_path):
    cfg = tmp_path / "unstable.toml"
    cfg.write_text('[physics]\nintegrator = "euler"\ndamping_time = 0.0\n')
    db = tmp_path / "u.db"
    p = cli("sweep", "mixed", "--config", str(cfg), "--duration", "5", "--workers", "1",
            "--store", str(db), "--quiet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    s = cli("sweep-status", "--store", str(db), "--json")
    assert json.loads(s.stdout) == {"total": 3, "done": 3, "failed": 0, "unstable": 3,
                                    "stale": 0}
    rows = _rows(db)
    assert all(r["summary"]["reason"] and r["pattern"] is None for r in rows.values())
    assert all(r["attempts"] == 1 for r in rows.values())        # not retried
    f = cli("figure", "mixed", "--store", str(db), "--out", str(tmp_path / "u.png"))
    assert f.returncode == 0 and f.stderr == "", f.stderr


def test_figure_of_an_experiment_the_store_lacks(tmp_path):
    db = tmp_path / "x.db"
    engine.run("mixed", store=db, grid="quick", duration=0.5, workers=1, progress=False)
    p = cli("figure", "climb", "--store", str(db))
    assert p.returncode == 2 and "holds no climb sweep (it holds: mixed)" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


# --- resume after kill -9 ---------------------------------------------------------------

def _finished(db):
    try:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
        try:
            return dict((k, (s, a, f, sess)) for k, s, a, f, sess in con.execute(
                "SELECT key, status, attempts, finished, session FROM runs "
                "WHERE status IN ('ok', 'unstable', 'fell')"))
        finally:
            con.close()
    except sqlite3.Error:
        return {}


def test_kill_9_mid_sweep_then_resume(tmp_path):
    db = tmp_path / "k.db"
    args = [sys.executable, "-m", "centipede", "sweep", "leg-length", "--grid", "quick",
            "--variants", "A,C", "--trials", "2", "--duration", "3", "--workers", "2",
            "--chunk", "2", "--store", str(db), "--quiet"]
    total = 4 * 4 * 2 * 2
    p = subprocess.Popen(args, start_new_session=True, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while time.time() < deadline and len(_finished(db)) < 8 and p.poll() is None:
        time.sleep(0.02)
    os.kill(p.pid, signal.SIGKILL)
    p.wait()
    p.stderr.close()
    killed = _finished(db)
    assert 8 <= len(killed) < total, "the sweep was not killed mid-way"
    # its workers notice and exit on their own
    for _ in range(100):
        try:
            os.killpg(p.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.1)
    else:
        os.killpg(p.pid, signal.SIGKILL)
        pytest.fail("worker processes outlived the killed sweep")

    again = subprocess.run(args, capture_output=True, text=True, timeout=240)
    assert again.returncode == 0, again.stderr
    rows = _rows(db, "leg-length")
    assert len(rows) == total
    assert all(r["status"] == "ok" and r["attempts"] == 1 for r in rows.values())
    con = sqlite3.connect(db)
    assert con.execute("SELECT COUNT(*), COUNT(DISTINCT key) FROM runs").fetchone() == \
        (total, total)
    con.close()
    after = _finished(db)
    assert {k: after[k] for k in killed} == killed              # not recomputed
    with Store(db, create=False) as st:
        sessions = st.sessions("leg-length")
    assert len(sessions) == 2 and sessions[1]["computed"] == total - len(killed)


# --- a worker that dies -----------------------------------------------------------------

def test_dead_worker_is_recorded_failed_and_retried_once(tmp_path, monkeypatch):
    kw = dict(grid="quick", variants=["C"], duration=1.0, progress=False)
    runs = EXPERIMENTS["mass"].spec(**{k: kw[k] for k in ("grid", "variants", "duration")}
                                    ).runs()
    bad = runs[5].key
    monkeypatch.setenv(engine.CRASH_KEYS, bad)
    db = tmp_path / "c.db"
    res = engine.run("mass", store=db, workers=2, chunk=4, **kw)
    assert res.computed == 15 and res.failed == 1
    rows = _rows(db)
    assert rows[bad]["status"] == "failed" and rows[bad]["attempts"] == 2
    assert "worker process died (killed by SIGKILL)" in rows[bad]["error"]
    ok = [r for k, r in rows.items() if k != bad]
    assert all(r["status"] == "ok" for r in ok)
    # its chunk-mates failed with it once, then succeeded alone; nobody else was touched
    assert sorted(r["attempts"] for r in ok) == [1] * 12 + [2] * 3
    with Store(db, create=False) as st:
        assert st.counts("mass") == {"total": 16, "done": 15, "failed": 1, "unstable": 0,
                                     "fell": 0, "pending": 0}
    # a restart leaves the twice-failed run alone; --retry-failed tries it once more
    assert engine.run("mass", store=db, workers=1, **kw).computed == 0
    monkeypatch.delenv(engine.CRASH_KEYS)
    res = engine.run("mass", store=db, workers=1, retry_failed=True, **kw)
    assert res.computed == 1 and _rows(db)[bad]["status"] == "ok"
    assert _rows(db)[bad]["attempts"] == 3


def test_a_crash_once_is_healed_by_the_retry(tmp_path, monkeypatch):
    runs = EXPERIMENTS["mixed"].spec("quick", duration=0.5).runs()
    monkeypatch.setenv(engine.CRASH_KEYS, runs[0].key)
    monkeypatch.setenv(engine.CRASH_ONCE, str(tmp_path / "crashed"))
    db = tmp_path / "o.db"
    res = engine.run("mixed", store=db, grid="quick", duration=0.5, workers=1, progress=False)
    assert res.failed == 0 and (tmp_path / "crashed").exists()
    r = _rows(db)[runs[0].key]
    assert r["status"] == "ok" and r["attempts"] == 2 and "died" in r["error"]


# --- dask --------------------------------------------------------------------------------

def test_dask_local_cluster(tmp_path, monkeypatch):
    import dask
    from distributed import LocalCluster
    crash = EXPERIMENTS["mass"].spec("quick", variants=["A+C"], duration=1.0).runs()[6].key
    monkeypatch.setenv(engine.CRASH_KEYS, crash)                # inherited by the workers
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                         dashboard_address=None) as cluster:
        addr = cluster.scheduler_address
        got = engine.run("mass", store=tmp_path / "d.db", grid="quick", variants=["C"],
                         duration=2.0, dask=addr, progress=False)
        assert got.backend == "dask" and got.workers == 2 and got.computed == 16
        # the CLI flag, and a crashing run on dask: failed after one retry, nobody else
        p = cli("sweep", "mass", "--grid", "quick", "--variants", "A+C", "--duration", "1",
                "--dask", addr, "--chunk", "4", "--store", str(tmp_path / "dc.db"),
                "--quiet")
        assert p.returncode == 0, p.stderr
    rows = _rows(tmp_path / "dc.db")
    assert rows[crash]["status"] == "failed" and rows[crash]["attempts"] == 2
    assert sorted(r["attempts"] for k, r in rows.items() if k != crash) == [1] * 12 + [2] * 3
    assert all(r["status"] == "ok" for k, r in rows.items() if k != crash)
    # bit-identical to the local backend
    monkeypatch.delenv(engine.CRASH_KEYS)
    engine.run("mass", store=tmp_path / "l.db", grid="quick", variants=["C"], duration=2.0,
               workers=2, progress=False)
    a, b = _rows(tmp_path / "d.db"), _rows(tmp_path / "l.db")
    assert a.keys() == b.keys()
    for k in a:
        sa = {x: y for x, y in a[k]["summary"].items() if x != "wall_s"}
        sb = {x: y for x, y in b[k]["summary"].items() if x != "wall_s"}
        assert sa == sb


# --- findings from data ------------------------------------------------------------------

def _synthetic(db, experiment, summary_of):
    """A store whose runs carry made-up summaries (no simulation): summary_of(run)."""
    spec = EXPERIMENTS[experiment].spec("quick", duration=1.0)
    runs = spec.runs()
    with Store(db) as st:
        st.register(spec, runs)
        st.finish([{"key": r.key, "summary": summary_of(r)} for r in runs], session=None)


def _walk(pattern, distance, undulation=1.0, status="ok"):
    return {"status": status, "pattern": pattern, "distance": distance,
            "undulation_mean": undulation}


def test_findings_are_computed_from_the_data(tmp_path):
    def paper_like(r):
        leg, b = r.value, r.beta
        if r.variant == "A":
            p = ("direct_high" if leg > 5 else "direct_low") if b < 0.5 else \
                "not_converged" if b < 1 else ("retrograde_high" if leg > 5 else
                                               "retrograde_low")
            speed = 50 if p.startswith("direct") else 300
            return _walk(p, speed + 20 * min(leg, 6.5) - 10 * max(0, leg - 6.5), 0.5 * leg)
        if r.variant == "C":
            return _walk("peristaltic" if b > 1 else "in_phase",
                         400 if (leg > 5 and b < 1) else 100)
        p = "peristaltic" if (leg >= 6 and b >= 2) else \
            ("direct_low" if b < 0.5 else "retrograde_high")
        return _walk(p, 200)

    _synthetic(tmp_path / "good.db", "leg-length", paper_like)
    got = {f.id: f for f in report.evaluate(tmp_path / "good.db")}
    for fid in ("1.1", "1.2", "1.3", "1.5", "1.6", "1.8", "1.9", "1.10", "1.11", "1.12",
                "1.13"):
        assert got[fid].holds is True, (fid, got[fid].numbers)
    assert got["1.4"].holds is True                # all four undulation patterns appear
    assert got["1.7"].holds is False and "0" in got["1.7"].numbers   # direct only at beta 0
    assert got["3.1"].holds is None and "no climb sweep" in got["3.1"].numbers

    def c_everywhere(r):
        return _walk("in_phase", 500 if r.variant == "C" else 100)
    _synthetic(tmp_path / "bad.db", "leg-length", c_everywhere)
    got = {f.id: f for f in report.evaluate(tmp_path / "bad.db")}
    assert got["1.1"].holds is False and "C 16/16 (100 %)" in got["1.1"].numbers
    assert got["1.4"].holds is False                # A in-phase, not undulation


def test_climbing_findings_count_falls(tmp_path):
    def climb(r):
        if r.variant == "A":
            return {"status": "fell", "pattern": None, "distance": 1.0}
        best = 40.0 if r.variant == "C" else 35.0
        d = best if r.beta > 0.5 else 0.5
        p = "peristaltic" if (r.variant == "C" or r.value >= 60) else "retrograde_high"
        return _walk(p, d)
    _synthetic(tmp_path / "climb.db", "climb", climb)
    got = {f.id: f for f in report.evaluate(tmp_path / "climb.db")}
    assert got["3.1"].holds and got["3.2"].holds and got["3.3"].holds and got["3.4"].holds
    assert "fell 100 %" in got["3.1"].numbers
    assert got["3.5"].holds is None                  # A never held on: nothing to classify
    assert got["3.6"].holds and got["3.7"].holds and got["3.8"].holds
    ds = data.load_dataset(tmp_path / "climb.db", "climb")
    cond = data.conditions(ds)
    a = cond[cond["variant"] == "A"]
    assert (a["fell"] == 1).all() and (a["held"] == 0).all() and a["pattern"].isna().all()


# --- the whole reproduction --------------------------------------------------------------

def test_reproduce_quick_writes_report_and_figures(tmp_path):
    out = tmp_path / "rep"
    p = cli("reproduce", "--grid", "quick", "--duration", "2", "--workers", "2",
            "--out", str(out), "--quiet")
    assert p.returncode == 0, p.stderr
    text = (out / "REPORT.md").read_text()
    for name in EXPERIMENTS:
        assert (out / f"{name}.png").stat().st_size > 10_000
        assert f"]({name}.png)" in text
    rows = [ln for ln in text.splitlines() if ln.startswith("| ") and ln[2:3].isdigit()]
    assert len([r for r in rows if r.count("|") >= 6]) >= len(report.FINDINGS)
    for fid, *_ in report.FINDINGS:
        assert f"| {fid} |" in text
    assert "centipede reproduce --grid quick" in text and "wall time" in text
    assert "- cost of the whole reproduction: " in text and "of sweep wall time" in text
    with Store(out / "store.db", create=False) as st:
        assert set(st.experiments()) == set(EXPERIMENTS)
        assert st.counts()["pending"] == 0
    series = data.load_series(out / "store.db")
    assert series["ipd_mean"].shape[2:4] == (4, 1)
    assert np.isfinite(series["ipd_mean"].values).any()
    e = cli("export", "--store", str(out / "store.db"), "--format", "netcdf")
    assert e.returncode == 0, e.stderr
    import xarray as xr
    with xr.open_dataset(out / "store.nc", group="climb") as nc:
        assert nc["pattern"].dims == ("variant", "beta", "incline", "trial")
    with xr.open_dataset(out / "store.nc", group="mixed-series") as nc:
        assert nc["cpd_std"].dims == ("variant", "beta", "part", "trial", "t")
        assert list(nc["part"].values) == list(data.PARTS)
    again = cli("reproduce", "--grid", "quick", "--duration", "2", "--out", str(out),
                "--quiet")
    assert again.returncode == 0 and len(_rows(out / "store.db")) == 48 * 3 + 3


def test_reproduce_config_is_the_base_of_every_run(tmp_path):
    """--config puts a base config under all four experiments' runs (as sweep --config
    does), the report names the body model, and a bad file is one line, exit 2, before
    anything is written."""
    toml = tmp_path / "segments.toml"
    toml.write_text('[body]\nmodel = "segments"\n')
    out = tmp_path / "rep"
    p = cli("reproduce", "--grid", "quick", "--duration", "0.05", "--workers", "2",
            "--config", str(toml), "--out", str(out), "--quiet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    with Store(out / "store.db", create=False) as st:
        assert set(st.experiments()) == set(EXPERIMENTS)
        for name in EXPERIMENTS:
            assert st.spec(name).base == {"body": {"model": "segments"}}
        cfgs = st.configs([r["key"] for r in st.rows()])
    assert len(cfgs) == 48 * 3 + 3
    assert {c["body"]["model"] for c in cfgs.values()} == {"segments"}
    # each experiment's own parameters still override the base (Exp. 1 sweeps leg length)
    assert len({json.dumps(c["body"]["leg_length"]) for c in cfgs.values()}) > 2
    text = (out / "REPORT.md").read_text()
    assert "- body model: segments" in text and '"model": "segments"' in text
    assert "--config" in text                     # the command line, to rerun it
    bad = tmp_path / "bad.toml"
    bad.write_text('[body]\nmodel = "blob"\n')
    b = cli("reproduce", "--config", str(bad), "--out", str(tmp_path / "none"), cwd=tmp_path)
    lines = b.stderr.strip().splitlines()
    assert b.returncode == 2 and len(lines) == 1 and "body.model" in lines[0], b.stderr
    assert "rigid, segments" in lines[0] and not (tmp_path / "none").exists()


def test_classify_patterns_named_in_figures():
    from centipede.sweep import figures
    assert set(figures.LABELS) == set(classify.PATTERNS)
    assert len(figures.PATTERN_COLOURS) == len(classify.PATTERNS)


def test_figure_title_names_a_non_default_calibration():
    class Ds:
        attrs = {"base_config": json.dumps({"physics": {"pitch_scale": 15.0,
                                                        "pole_dampratio": 3.0}})}
    line = figures._calibration_line(Ds())
    assert "NOT the default calibration" in line
    assert "physics.pitch_scale = 15" in line and "physics.pole_dampratio = 3" in line
    Ds.attrs = {"base_config": "{}"}
    assert figures._calibration_line(Ds()) == ""


def test_a_store_of_another_body_model_version_says_it_is_stale(tmp_path, monkeypatch):
    """Runs keep their key; when a body model's physics version moves on, the store's
    runs of that model no longer match their configs' keys and sweep-status says so."""
    from centipede import config
    toml = tmp_path / "segments.toml"
    toml.write_text('[body]\nmodel = "segments"\n')
    db = tmp_path / "s.db"
    p = cli("sweep", "mixed", "--config", str(toml), "--duration", "0.5", "--workers", "1",
            "--store", str(db), "--quiet", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    with Store(db, create=False) as st:
        assert st.stale("mixed") == 0
        monkeypatch.setitem(config.MODEL_VERSIONS, "segments",
                            config.MODEL_VERSIONS["segments"] + 1)
        assert st.stale("mixed") == 3
    monkeypatch.undo()
    s = cli("sweep-status", "--store", str(db))
    assert s.returncode == 0 and "stale" not in s.stdout
