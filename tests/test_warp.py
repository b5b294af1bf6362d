"""The MuJoCo Warp backend (centipede.warp_backend) against the CPU engine, on Warp's CPU
device by default (CENTIPEDE_WARP_DEVICE=cuda:0 runs the same tests on a GPU).

The first use of each Warp kernel compiles it (about a minute for MuJoCo Warp's on this
machine) and caches it in Warp's kernel cache (~/.cache/warp), so only a cold cache pays
that; the runs here are short so that the file stays quick on the CPU device.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from centipede import cli as ccli
from centipede import resolve, sim

wb = pytest.importorskip(
    "centipede.warp_backend", reason="centipede.warp_backend failed to import")
if wb.missing():
    pytest.skip(f"{wb.missing()} (the gpu extra is not installed)", allow_module_level=True)

DEVICE = os.environ.get("CENTIPEDE_WARP_DEVICE", "cpu")
CPU_DEVICE = DEVICE == "cpu"


def cli(*args, cwd=None, timeout=600):
    return subprocess.run([sys.executable, "-m", "centipede", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout)


def _walk(seed, **kw):
    return resolve(duration=kw.pop("duration", 5.0), seed=seed, **kw)


CLIMB = {"scenario": "climb", "incline": 90.0, "leg_length": 1.5, "variant": "C",
         "beta": 0.0}


@pytest.fixture(scope="module")
def paired():
    """The default walker, seeds 0-3, and the bench's vertical climb, seeds 1-2, for 5 s
    on both engines: (cfgs, warp results, cpu results)."""
    cfgs = [_walk(s) for s in range(4)] + [_walk(s, **CLIMB) for s in (1, 2)]
    warp = sim.run_batch(cfgs, record="tail", backend="warp", device=DEVICE)
    cpu = sim.run_batch(cfgs[:4], record="tail") + sim.run_batch(cfgs[4:], record="tail")
    return cfgs, warp, cpu


def test_short_runs_agree_with_the_cpu_engine(paired):
    # measured on the CPU device (5 s, these seeds): walking distances differ by 1-6 %
    # per run and 1.4 % on the mean; climbing by < 0.5 %. Tolerances leave room for
    # other float32 arithmetic (a GPU) but would catch a wrong sign, gain or index.
    cfgs, warp, cpu = paired
    for a, b in zip(warp, cpu):
        assert a.summary["status"] == b.summary["status"] == "ok"
        assert np.isfinite(a.summary["distance"])
        assert set(a.summary) == set(b.summary)
        assert a.summary["simulated"] == b.summary["simulated"]
    dw = np.array([r.summary["distance"] for r in warp])
    dc = np.array([r.summary["distance"] for r in cpu])
    rel = np.abs(dw - dc) / np.abs(dc)
    assert rel[:4].max() < 0.15, rel
    assert abs(dw[:4].mean() - dc[:4].mean()) / dc[:4].mean() < 0.05
    assert rel[4:].max() < 0.05, rel
    # the recorder ring holds the same quantities: foot forces, segment points
    for key in ("foot_force_left", "segment_front", "actuator_length_left"):
        assert warp[0].timeseries[key].shape == cpu[0].timeseries[key].shape
    front_w = warp[0].timeseries["segment_front"][-1]
    front_c = cpu[0].timeseries["segment_front"][-1]
    assert np.abs(front_w - front_c).max() < 0.1 * np.abs(front_c).max()


@pytest.mark.parametrize("body", ["segments", "mass_points"])
def test_the_compliant_bodies_run(body):
    # nothing here is body-specific beyond model.Layout (its indices and drive_mix): the
    # segments body (nv 360) and the mass_points body (nv 654, the muscles on each side's
    # own link) step as they are; measured at 2 s (segments) and 1 s (mass_points):
    # distances 2-8 % off the CPU engine's. Their steps cost 5-20x the rigid one's, on
    # the CPU device too, so these runs are short. The muscles' lengths after 1 s agree
    # to well within a contraction (a drive mixed wrongly moves them by ~0.1).
    cs = [resolve({"body": {"model": body}}, duration=1.0, seed=s) for s in range(2)]
    warp = wb.run_batch(cs, device=DEVICE)
    cpu = sim.run_batch(cs, record="tail")
    for a, b in zip(warp, cpu):
        assert a.summary["status"] == b.summary["status"] == "ok"
        assert a.summary["distance"] == pytest.approx(b.summary["distance"], rel=0.25)
        for side in ("left", "right"):
            lw = a.timeseries[f"actuator_length_{side}"][-1]
            lc = b.timeseries[f"actuator_length_{side}"][-1]
            assert np.abs(lw - lc).max() < 0.03, (side, lw, lc)


def test_the_foot_pressure_sensor_reads_as_on_the_cpu():
    # body.foot_sensor "pressure": one touch value per foot, its other two components
    # absent (-1 in the layout, read as 0 by both engines). Measured on the CPU device
    # (1 s, seeds 0-1): mean recorded foot force 5.82 / 5.84 on warp against 5.71 / 5.70
    # on the CPU engine (the net contact force: 13.9 / 13.4 against 14.2 / 13.4). Row by
    # row the engines differ in the first steps either way (warp's first rows already
    # hold contact), so the means are compared.
    cs = [resolve({"body": {"foot_sensor": "pressure"}}, duration=1.0, seed=s)
          for s in range(2)]
    warp = wb.run_batch(cs, device=DEVICE)
    cpu = sim.run_batch(cs, record="tail")
    for a, b in zip(warp, cpu):
        assert a.summary["status"] == b.summary["status"] == "ok"
        assert a.summary["distance"] == pytest.approx(b.summary["distance"], rel=0.25)
        fw, fc = a.timeseries["foot_force_left"], b.timeseries["foot_force_left"]
        assert fc.mean() > 1.0
        assert fw.mean() == pytest.approx(fc.mean(), rel=0.10)


def test_a_world_does_not_depend_on_its_batch_mates():
    # leg lengths 1.5 and 3.0 share one device model (per-world body_pos, geom_size, ...)
    a = _walk(0, duration=1.0, leg_length=1.5)
    b = _walk(1, duration=1.0, leg_length=3.0, trunk_mass=0.9, beta=2.5, variant="C")
    a1 = a.replace(sim={"seed": 1})
    assert wb.groups([a, b], device=DEVICE) == [[0, 1]]
    mixed = wb.run_batch([a, b], device=DEVICE)
    same = wb.run_batch([a, a1], device=DEVICE)
    again = wb.run_batch([a, b], device=DEVICE)
    alone = wb.run_batch([b], device=DEVICE)[0]
    assert mixed[0].summary["distance"] != mixed[1].summary["distance"]
    if CPU_DEVICE:
        # serial kernels: same batch size, same result bit for bit, whoever the mates are
        assert mixed[0].summary["distance"] == same[0].summary["distance"]
        assert [r.summary["distance"] for r in mixed] == [r.summary["distance"]
                                                          for r in again]
        np.testing.assert_array_equal(mixed[0].timeseries["phase_left"],
                                      same[0].timeseries["phase_left"])
    # another batch size changes MuJoCo Warp's float32 rounding only (measured: 1e-5
    # relative over 1 s), and so does a GPU's contact order
    assert mixed[0].summary["distance"] == pytest.approx(same[0].summary["distance"],
                                                         rel=1e-3)
    assert mixed[1].summary["distance"] == pytest.approx(alone.summary["distance"], rel=1e-3)


def test_a_solver_mujoco_warp_lacks_is_refused_naming_the_field(tmp_path):
    # PGS is a CPU solver only (mujoco_warp.SolverType: CG, Newton); asked of the warp
    # backend it is one line naming physics.solver, before anything runs or is stored
    from centipede import ConfigError
    with pytest.raises(ConfigError, match=r"^physics\.solver: .*Newton, CG.*'PGS'"):
        wb.run_batch([resolve({"physics": {"solver": "PGS"}}, duration=0.1)], device=DEVICE)
    cfg = tmp_path / "pgs.toml"
    cfg.write_text('[physics]\nsolver = "PGS"\n')
    r = cli("sweep", "leg-length", "--backend", "warp", "--device", DEVICE, "--config",
            str(cfg), "--store", str(tmp_path / "s.db"), "--quiet")
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "physics.solver" in r.stderr
    assert not (tmp_path / "s.db").exists()


def test_groups_by_model():
    base = _walk(0, duration=1.0)
    cfgs = [base, base.replace(sim={"seed": 3}), _walk(0, duration=1.0, trunk_mass=1.2),
            _walk(0, duration=1.0, leg_length=2.0), _walk(0, duration=1.0, segments=8),
            _walk(0, duration=2.0)]
    got = wb.groups(cfgs, device=DEVICE)
    # mass and leg length vary per world; segments and duration need their own batches
    assert sorted(map(sorted, got)) == [[0, 1, 2, 3], [4], [5]]


def test_inclined_poles_share_a_batch():
    # the pole is a static geom, whose frame MuJoCo Warp computes once per world: each
    # world must get its own incline's (a shared one put every pole at the first's)
    cs = [_walk(0, duration=0.2, **{**CLIMB, "incline": i}) for i in (0.0, 60.0)]
    assert wb.groups(cs, device=DEVICE) == [[0, 1]]
    merged = wb.run_batch(cs, device=DEVICE)
    for c, m in zip(cs, merged):
        alone = wb.run_batch([c], device=DEVICE)[0]
        cpu = sim.run(c, record="tail")
        assert m.summary["distance"] == pytest.approx(alone.summary["distance"], rel=1e-3)
        assert m.summary["distance"] == pytest.approx(cpu.summary["distance"], abs=0.01)


def test_an_unstable_world_stops_alone(monkeypatch):
    cfgs = [_walk(s, duration=1.2) for s in range(3)]
    clean = wb.run_batch(cfgs, device=DEVICE)
    real = wb._initial_qpos

    def poisoned(cs, g):
        q = real(cs, g)
        q[1, 2] = np.nan                  # world 1's root height
        return q
    monkeypatch.setattr(wb, "_initial_qpos", poisoned)
    bad = wb.run_batch(cfgs, device=DEVICE)
    assert bad[1].summary["status"] == "unstable"
    assert bad[1].summary["reason"] == "NaN/Inf in the state"
    assert bad[1].summary["simulated"] == pytest.approx(1.0)     # the first check, 1 s
    assert bad[1].summary["distance"] is None
    for i in (0, 2):
        assert bad[i].summary["status"] == "ok"
        if CPU_DEVICE:
            assert bad[i].summary["distance"] == clean[i].summary["distance"]
        else:
            assert bad[i].summary["distance"] == pytest.approx(clean[i].summary["distance"],
                                                               rel=1e-3)


def test_a_full_contact_buffer_stops_that_world(monkeypatch):
    monkeypatch.setattr(wb, "_sizes", lambda m: (2, 6))      # 2 contacts, 6 rows a world
    res = wb.run_batch([_walk(0, duration=1.2)], device=DEVICE)[0]
    assert res.summary["status"] == "unstable"
    assert "buffer full" in res.summary["reason"]


def test_using_all_solver_iterations_is_not_unstable():
    # MuJoCo Warp flags a step that used all its iterations in the same overflow mask as
    # a full buffer; the CPU engine carries on there, and so does this backend
    cfg = resolve({"physics": {"iterations": 1}}, duration=1.2)
    res = wb.run_batch([cfg], device=DEVICE)[0]
    assert res.summary["status"] == sim.run(cfg, record="tail").summary["status"] == "ok"


def test_sweep_writes_the_cpu_paths_rows(tmp_path):
    from centipede.sweep.store import Store
    args = ("sweep", "climb", "--duration", "0.2", "--quiet")
    pw = cli(*args, "--store", "w.db", "--backend", "warp", "--device", DEVICE, cwd=tmp_path)
    assert pw.returncode == 0, pw.stderr
    pc = cli(*args, "--store", "c.db", "--workers", "1", cwd=tmp_path)
    assert pc.returncode == 0, pc.stderr
    rows = {}
    for name in ("w", "c"):
        with Store(tmp_path / f"{name}.db", create=False) as st:
            rows[name] = {r["key"]: r for r in st.rows("climb")}
    assert rows["w"].keys() == rows["c"].keys() and len(rows["w"]) == 48
    for k, rw in rows["w"].items():
        rc = rows["c"][k]
        assert set(rw) == set(rc)
        assert rw["status"] == rc["status"] == "ok"
        assert set(rw["summary"]) == set(rc["summary"])
        assert rw["distance"] == pytest.approx(rc["distance"], rel=0.2, abs=0.05)
    with Store(tmp_path / "w.db", create=False) as st:
        backends = [r[0] for r in st.db.execute("SELECT backend FROM sessions")]
    assert backends == ["warp"]


def test_bench_json():
    p = cli("bench", "--backend", "warp", "--device", DEVICE, "--worlds", "2,3",
            "--duration", "0.2", "--json")
    assert p.returncode == 0, p.stderr
    r = json.loads(p.stdout)
    assert set(r["worlds"]) == {"2", "3"} and r["device"] == wb.check_device(DEVICE)
    for row in r["worlds"].values():
        assert row["ok"] == row["worlds"] and row["world_steps_per_s"] > 0
        assert row["evals_100s_per_s"] == pytest.approx(row["world_steps_per_s"] / 5000)
    assert r["exp1_full_grid_s"] > 0


BAD = [
    (("sweep", "mass", "--backend", "gpu"), "--backend", "cpu"),
    (("sweep", "mass", "--backend", "warp", "--device", "tpu"), "--device", "cuda:N"),
    (("sweep", "mass", "--backend", "warp", "--device", "cpu", "--worlds", "0"), "--worlds",
     "[1, 65536]"),
    (("sweep", "mass", "--backend", "warp", "--device", "cpu", "--workers", "2"), "--workers",
     "--backend warp"),
    (("sweep", "mass", "--backend", "warp", "--device", "cpu", "--chunk", "4"), "--chunk",
     "--worlds"),
    (("sweep", "mass", "--device", "cpu"), "--device", "--backend warp"),
    (("reproduce", "--worlds", "8"), "--worlds", "--backend warp"),
    (("bench", "--backend", "warp", "--worlds", "0,4"), "--worlds", "[1, 65536]"),
    (("bench", "--backend", "warp", "--device", "cuda:9"), "--device", "cuda:N"),
    (("bench", "--device", "cpu"), "--device", "--backend warp"),
]


@pytest.mark.parametrize("args,flag,allowed", BAD)
def test_bad_input_one_line_exit_2(args, flag, allowed, tmp_path):
    p = cli(*args, cwd=tmp_path, timeout=120)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0] and allowed in lines[0], p.stderr
    assert not list(tmp_path.iterdir())          # nothing written


@pytest.mark.parametrize("args", [("sweep", "mass", "--backend", "warp"),
                                  ("bench", "--backend", "warp")])
def test_without_the_extra_one_line_names_the_install(args, monkeypatch, capsys):
    import importlib.util
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "mujoco_warp" else real(name, *a))
    assert ccli.main(list(args)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install 'centipede[gpu]'" in err[0], err
