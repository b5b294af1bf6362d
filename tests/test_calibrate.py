"""centipede calibrate: space / targets parsing, the objective on synthetic evaluations,
the perturbation term, resume after kill -9, and bad input."""

import csv
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from centipede import ConfigError, load_toml, resolve
from centipede.calibrate import objective
from centipede.calibrate.objective import Outcome, condition_outcome, score
from centipede.calibrate.space import load_space, parse_space
from centipede.calibrate.targets import load_targets, parse_targets

ROOT = Path(__file__).resolve().parents[1]
CAL = ROOT / "calibration"
SMOKE = ["--space", str(CAL / "smoke-space.toml"), "--targets", str(CAL / "smoke-targets.toml")]


# --- space ----------------------------------------------------------------------------

def test_shipped_spaces_parse():
    for name in ("space", "smoke-space", "walking-space", "climbing-space"):
        sp = load_space(CAL / f"{name}.toml")
        assert sp.params
        for values in sp.enqueue:                 # every enqueued setting resolves
            resolve(sp.setting(values))
    smoke = load_space(CAL / "smoke-space.toml")
    assert smoke.names == ("physics.hip_scale",)
    assert smoke.enqueue == ({"physics.hip_scale": 0.6},)        # the current default


def test_every_shipped_toml_loads():
    """Every space, targets file and run config the repo ships (calibration/, configs/,
    bench/configs/) parses, every enqueued setting and every run config resolves, and
    each targets file's conditions resolve: the docs cite them by path."""
    from centipede.calibrate.space import nest
    files = sorted(CAL.glob("*.toml")) + sorted((ROOT / "configs").glob("*.toml")) \
        + sorted((ROOT / "bench" / "configs").glob("*.toml"))
    kinds = {"space": 0, "targets": 0, "config": 0}
    for f in files:
        if f.name == "space.toml" or f.name.endswith("-space.toml"):
            sp = load_space(f)
            assert sp.params, f
            for values in sp.enqueue:
                resolve(sp.setting(values))
            kinds["space"] += 1
        elif f.name == "targets.toml" or f.name.endswith("-targets.toml"):
            t = load_targets(f)
            assert t.targets, f
            for c in t.conditions:
                resolve(nest(c.config))
            kinds["targets"] += 1
        else:
            cfg = resolve(load_toml(f))
            assert cfg.key(), f
            kinds["config"] += 1
    assert kinds["space"] >= 8 and kinds["targets"] >= 7 and kinds["config"] >= 12, kinds


def test_space_parses_kinds_and_fixed():
    sp = parse_space({
        "parameters": {"physics.contact_timeconst": {"low": 0.01, "high": 0.1, "log": True},
                       "physics.iterations": {"low": 10, "high": 40, "int": True},
                       "physics.cone": {"choices": ["elliptic", "pyramidal"]},
                       "body.foot_knee.rot_k": {"low": 1000, "high": 9000}},
        "fixed": {"physics": {"pitch_scale": 2.0}, "physics.slide_scale": 0.7},
        "enqueue": [{"physics.iterations": 20}]})
    assert [p.log for p in sp.params] == [True, False, False, False]
    assert sp.params[1].integer and sp.params[2].choices == ("elliptic", "pyramidal")
    assert sp.fixed == {"physics.pitch_scale": 2.0, "physics.slide_scale": 0.7}
    # unspecified parameters of an enqueued setting take their defaults
    assert sp.enqueue[0]["physics.cone"] == "elliptic"
    assert sp.enqueue[0]["body.foot_knee.rot_k"] == 7000
    cfg = resolve(sp.setting({**sp.enqueue[0], "physics.contact_timeconst": 0.05}))
    assert cfg.physics.pitch_scale == 2.0 and cfg.physics.contact_timeconst == 0.05
    assert cfg.body.foot_knee.rot_k == 7000 and cfg.body.foot_knee.rot_d == 40


@pytest.mark.parametrize("params, fragment", [
    ({"physics.hip_scal": {"low": 0.1, "high": 1}}, "physics.hip_scal: unknown parameter"),
    ({"physic.hip_scale": {"low": 0.1, "high": 1}}, "physic.hip_scale: unknown parameter"),
    ({"physics.hip_scale": {"low": 1.0, "high": 0.5}}, "needs low < high"),
    ({"physics.hip_scale": {"low": 0.0, "high": 1, "log": True}}, "log = true needs low > 0"),
    ({"physics.hip_scale": {"low": -1.0, "high": 1}}, "low: physics.hip_scale: must be"),
    ({"physics.iterations": {"low": 1, "high": 5000, "int": True}}, "[1, 1000]"),
    ({"physics.cone": {"low": 0, "high": 1}}, "is not numeric"),
    ({"physics.hip_scale": {"low": 0.1}}, "needs low and high"),
    ({"physics.hip_scale": {"low": 0.1, "high": 1, "step": 0.1}}, "step: unknown key"),
    ({"body.foot_knee.rot_x": {"low": 1, "high": 2}}, "body.foot_knee has"),
])
def test_space_bad_ranges_and_names_are_one_line_errors(params, fragment):
    with pytest.raises(ConfigError) as e:
        parse_space({"parameters": params}, path="s.toml")
    msg = str(e.value)
    assert fragment in msg and msg.startswith("s.toml: ") and "\n" not in msg


def test_space_other_errors():
    with pytest.raises(ConfigError, match="needs at least one parameter"):
        parse_space({})
    with pytest.raises(ConfigError, match="seed: unknown key"):
        parse_space({"parameters": {"physics.hip_scale": {"low": 0.1, "high": 1}}, "seed": 1})
    with pytest.raises(ConfigError, match="is also a searched parameter"):
        parse_space({"parameters": {"physics.hip_scale": {"low": 0.1, "high": 1}},
                     "fixed": {"physics.hip_scale": 0.5}})
    with pytest.raises(ConfigError, match="outside the parameter's range"):
        parse_space({"parameters": {"physics.hip_scale": {"low": 0.7, "high": 1}},
                     "enqueue_defaults": True})
    with pytest.raises(ConfigError, match=r"fixed\.physics\.gravity: must be"):
        parse_space({"parameters": {"physics.hip_scale": {"low": 0.1, "high": 1}},
                     "fixed": {"physics.gravity": -3}})


# --- targets --------------------------------------------------------------------------

def test_shipped_targets_parse():
    t = load_targets(CAL / "targets.toml")
    ids = {f.finding for f in t.findings}
    from centipede.sweep.report import FINDINGS
    assert ids == {f[0] for f in FINDINGS}                # every Exp. 1 and 3 finding
    assert t.experiments() == ("leg-length", "climb")
    names = {c.name for c in t.conditions}
    assert {"A-beta2-leg3-retrograde", "C-climbs-vertical-pole"} <= names
    assert all(len(c.seeds) >= 5 for c in t.conditions) and t.grid.trials >= 5
    assert t.perturbations == ("solver", "timestep")
    smoke = load_targets(CAL / "smoke-targets.toml")
    (c,) = smoke.targets
    assert c.seeds == (0, 1) and c.duration == 10.0
    assert c.config == {"controller.variant": "A+C", "controller.beta": 3.0,
                        "body.leg_length": 8.0}
    for name in ("walking-targets", "climbing-targets"):
        assert load_targets(CAL / f"{name}.toml").conditions


def _one(**kw):
    t = {"name": "x", "config": {"variant": "A"}, "patterns": ["direct_low"], **kw}
    return parse_targets({"target": [t]}, path="t.toml")


@pytest.mark.parametrize("data, fragment", [
    ({"target": [{"finding": "9.9"}]}, "finding: must be one of 1.1"),
    ({"target": [{"name": "x", "patterns": ["walking"]}]}, "patterns: must be a non-empty"),
    ({"target": [{"name": "x", "config": {"beta": 20}}]}, "controller.beta: must be"),
    ({"target": [{"name": "x", "config": {"seed": 3}, "all_ok": True}]}, "set by the target"),
    ({"target": [{"name": "x", "config": {"physics.bogus": 3}, "all_ok": True}]},
     "physics.bogus: unknown parameter"),
    ({"target": [{"name": "x"}]}, "a condition needs a test"),
    ({"target": [{"name": "x", "all_ok": True, "farther_than": "y"}]}, "must name another"),
    ({"target": [{"name": "x", "all_ok": True, "weight": 0}]}, "weight: must be a number"),
    ({"target": [{"name": "x", "all_ok": True}, {"name": "x", "all_ok": True}]},
     "two targets are named"),
    ({"objective": {"perturbations": ["gravity"]}, "target": [{"finding": "1.1"}]},
     "perturbations: must be a list"),
    ({"objective": {"seeds": 0}, "target": [{"finding": "1.1"}]}, "seeds: must be a count"),
    ({"grid": {"grid": "huge"}, "target": [{"finding": "1.1"}]}, "grid.grid: must be one of"),
    ({"targets": []}, "targets: unknown key"),
])
def test_targets_bad_input_is_one_line(data, fragment):
    with pytest.raises(ConfigError) as e:
        parse_targets(data, path="t.toml")
    assert fragment in str(e.value) and "\n" not in str(e.value)


# --- the objective on synthetic evaluations --------------------------------------------

def _s(pattern=None, status="ok", distance=10.0):
    return {"status": status, "pattern": pattern, "distance": distance}


def test_condition_patterns_need_a_majority_of_seeds():
    c = _one().conditions[0]
    three = [_s("direct_low")] * 3 + [_s("retrograde_low"), _s("not_converged")]
    two = [_s("direct_low")] * 2 + [_s("not_converged")] * 3
    assert condition_outcome(c, three) == Outcome(True, 0.6, condition_outcome(c, three).detail)
    o = condition_outcome(c, two)
    assert not o.holds and o.support == pytest.approx(0.4)
    # an unstable or failed run counts against the condition
    o = condition_outcome(c, [_s("direct_low")] * 2 + [_s(status="unstable"), None])
    assert not o.holds and o.support == 0.5
    strict = _one(pattern_share=1.0).conditions[0]
    assert not condition_outcome(strict, three).holds
    assert condition_outcome(strict, [_s("direct_low")] * 5).holds


def test_condition_distance_farther_and_all_ok():
    t = parse_targets({"target": [
        {"name": "c", "config": {"scenario": "climb"}, "distance_min": 3.0, "all_ok": True,
         "farther_than": "a"},
        {"name": "a", "config": {"scenario": "climb"}, "distance_max": 1.0}]})
    c, a = t.conditions
    cruns = [_s(distance=d) for d in (4.0, 5.0, 2.0, 6.0, 3.5)]
    aruns = [_s(distance=d) for d in (0.5, 6.0, 0.2, 0.1, 0.0)]
    o = condition_outcome(c, cruns, aruns)
    assert o.holds                       # mean 4.1 >= 3, all ok, 4.1 > 1.36
    # support: mean of the tests' seed shares: distance 4/5, farther 4/5, ok 5/5
    assert o.support == pytest.approx((0.8 + 0.8 + 1.0) / 3)
    fell = cruns[:4] + [_s(status="fell", distance=8.0)]
    o = condition_outcome(c, fell, aruns)
    assert not o.holds                   # one seed fell: all_ok fails
    assert "fell 1" in o.detail
    assert not condition_outcome(a, aruns).holds        # mean 1.36 > 1
    assert condition_outcome(a, aruns).support == 0.8


def _targets(n=2, **obj):
    return parse_targets({"objective": obj, "target": [
        {"name": f"t{i}", "config": {"variant": "A"}, "patterns": ["direct_low"],
         "weight": i + 1} for i in range(n)]})


def test_score_formula_on_synthetic_outcomes():
    tg = _targets()
    full = Outcome(True, 1.0)
    none = Outcome(False, 0.0)
    out = {"t0": {p: full for p in tg.physics}, "t1": {p: none for p in tg.physics}}
    s = score(tg, out)
    assert s.score == pytest.approx(1 / 3)          # weights 1 and 2
    assert s.holds == pytest.approx(1 / 3) and s.robust == pytest.approx(1 / 3)
    # the formula, by hand: m = (h + s) / 2; 0.5 nominal + 0.5 mean of perturbations
    out = {"t0": {"nominal": Outcome(True, 0.6), "solver": Outcome(False, 0.4),
                  "timestep": Outcome(True, 1.0)},
           "t1": {"nominal": Outcome(False, 0.2), "solver": Outcome(True, 0.8),
                  "timestep": Outcome(False, 0.0)}}
    m0 = 0.5 * 0.8 + 0.5 * (0.2 + 1.0) / 2
    m1 = 0.5 * 0.1 + 0.5 * (0.9 + 0.0) / 2
    s = score(tg, out)
    assert s.per_target == pytest.approx({"t0": m0, "t1": m1})
    assert s.score == pytest.approx((m0 + 2 * m1) / 3)
    assert s.holds == pytest.approx(1 / 3) and s.robust == 0.0


def test_knife_edge_scores_below_robust():
    """The perturbation term: the same nominal result scores low if it breaks when the
    solver is tightened or the step halved."""
    tg = _targets(1)
    nominal = Outcome(True, 0.6)
    edge = {"t0": {"nominal": nominal, "solver": Outcome(False, 0.4),
                   "timestep": Outcome(False, 0.4)}}
    robust = {"t0": {"nominal": nominal, "solver": Outcome(True, 0.6),
                     "timestep": Outcome(True, 0.8)}}
    assert score(tg, edge).score == pytest.approx(0.5)       # 0.5*0.8 + 0.5*0.2
    assert score(tg, robust).score > score(tg, edge).score + 0.3
    assert score(tg, edge).holds == score(tg, robust).holds == 1.0
    assert score(tg, edge).robust == 0.0 and score(tg, robust).robust == 1.0
    # without perturbations only the nominal physics counts
    flat = _targets(1, perturbations=[])
    assert score(flat, {"t0": {"nominal": nominal}}).score == pytest.approx(0.8)


def test_perturbed_runs_are_planned_as_documented():
    sp = load_space(CAL / "smoke-space.toml")
    tg = load_targets(CAL / "smoke-targets.toml")
    p = objective.plan(sp, tg, {"physics.hip_scale": 0.9})
    assert len(p.configs) == 6                     # 2 seeds x 3 physics
    by = {ph: [p.configs[k] for k in p.conditions[("AC-beta3-leg8-walks-75", ph)]]
          for ph in tg.physics}
    for ph, cfgs in by.items():
        assert [c.sim.seed for c in cfgs] == [0, 1]
        for c in cfgs:
            assert c.physics.hip_scale == 0.9 and c.sim.duration == 10.0
            assert c.controller.variant == "A+C" and c.body.leg_length == 8.0
    nom = by["nominal"][0].physics
    assert (nom.iterations, nom.tolerance, nom.timestep) == (20, 1e-6, 0.02)
    sol = by["solver"][0].physics
    assert (sol.iterations, sol.tolerance, sol.timestep) == (40, pytest.approx(1e-7), 0.02)
    half = by["timestep"][0]
    assert half.physics.timestep == 0.01 and half.substeps == 2
    assert half.physics.iterations == 20


def test_findings_plan_grids_and_judge_from_synthetic_runs():
    tg = parse_targets({"grid": {"grid": "quick", "trials": 2, "variants": ["A", "C"]},
                        "objective": {"perturbations": []},
                        "target": [{"finding": "1.5"}, {"finding": "1.9"}]})
    sp = parse_space({"parameters": {"physics.hip_scale": {"low": 0.3, "high": 1.2}}})
    p = objective.plan(sp, tg, {"physics.hip_scale": 0.6})
    spec, runs = p.grids[("leg-length", "nominal")]
    assert len(runs) == 2 * 4 * 4 * 2 and len(p.configs) == len(runs)
    # synthetic results: C always in-phase; A direct (slow) at beta 0, else retrograde
    fake = {}
    for r in runs:
        pat = "in_phase" if r.variant == "C" else (
            "direct_low" if r.beta == 0 else "retrograde_high")
        fake[r.key] = {"status": "ok", "pattern": pat, "undulation_mean": 3.0,
                       "distance": 5.0 if pat.startswith("direct") else 30.0}
    out = objective.judge(tg, p, fake)
    assert out["finding-1.5"]["nominal"].holds and out["finding-1.5"]["nominal"].support == 1
    assert out["finding-1.9"]["nominal"].holds
    # a run that failed for good leaves its cell empty, never a crash
    fake[runs[0].key] = None
    assert objective.judge(tg, p, fake)["finding-1.5"]["nominal"].holds


def test_a_target_cannot_set_a_searched_parameter():
    sp = parse_space({"parameters": {"controller.beta": {"low": 0.0, "high": 3.0}}})
    tg = parse_targets({"target": [{"name": "x", "config": {"beta": 2.0}, "all_ok": True}]})
    assert objective.conflicts(sp, tg) == [("controller.beta", "x")]
    grid = parse_targets({"target": [{"finding": "1.1"}]})
    sp2 = parse_space({"parameters": {"body.leg_length": {"low": 1.0, "high": 3.0}}})
    assert objective.conflicts(sp2, grid) == [("body.leg_length", "the leg-length grid")]


# --- the study: seeding and retries with a synthetic objective (no simulation) ---------

def _fake_evaluate(space, targets, values, **kw):
    x = values["physics.hip_scale"]
    s = 1.0 - abs(x - 0.8)
    o = {t.name: {p: Outcome(s > 0.9, s) for p in targets.physics} for t in targets.targets}
    return objective.Evaluation(s, float(s > 0.9), float(s > 0.9),
                                {t.name: s for t in targets.targets}, o, 0, 0.0)


class _Stop(BaseException):
    pass


@pytest.mark.parametrize("cut", [1, 4])        # during the first enqueued; a sampled one
def test_interrupted_study_resumes_with_the_same_proposals(tmp_path, monkeypatch, cut):
    from centipede.calibrate import study
    sp = parse_space({"parameters": {"physics.hip_scale": {"low": 0.3, "high": 1.2}},
                      "fixed": {"body": {"model": "rigid"}},
                      "enqueue_defaults": True, "enqueue": [{"physics.hip_scale": 1.1}]})
    tg = load_targets(CAL / "smoke-targets.toml")
    monkeypatch.setattr(study, "evaluate", _fake_evaluate)
    a = study.calibrate(space=sp, targets=tg, trials=6, study=tmp_path / "a.db",
                        progress=False)
    calls = {"n": 0}

    def dying(*args, **kw):
        calls["n"] += 1
        if calls["n"] == cut:
            raise _Stop()              # like a kill in the middle of a trial
        return _fake_evaluate(*args, **kw)
    monkeypatch.setattr(study, "evaluate", dying)
    with pytest.raises(_Stop):
        study.calibrate(space=sp, targets=tg, trials=6, study=tmp_path / "b.db",
                        progress=False)
    # the report tells a requeued trial still waiting from one already run again
    from centipede.calibrate.outputs import write_report
    cut_off = study.load(tmp_path / "b.db")
    assert study._recover(cut_off) == 1
    text = write_report(cut_off, tmp_path / "cut.md", study_path=None, imp=None).read_text()
    assert "1 cut off by an interruption" in text and "1 of which wait" in text
    monkeypatch.setattr(study, "evaluate", _fake_evaluate)
    b = study.calibrate(space=sp, targets=tg, trials=6, study=tmp_path / "b.db",
                        progress=False)
    assert a.complete == b.complete == 6
    pa = [t.params for t in study._complete(study.load(tmp_path / "a.db"))]
    sb = study.load(tmp_path / "b.db")
    pb = [t.params for t in sorted(study._complete(sb), key=lambda t: t.number)]
    assert pa == pb
    assert pa[:2] == [{"physics.hip_scale": 0.6}, {"physics.hip_scale": 1.1}]
    states = [t.state.name for t in sb.get_trials()]
    assert states.count("FAIL") == 1 and len(states) == 7
    assert a.best_score == b.best_score
    text = write_report(sb, tmp_path / "done.md", study_path=None, imp=None).read_text()
    assert "1 cut off by an interruption" in text and "wait" not in text
    # asking again for the trials it has only rewrites the outputs: no new session
    n = len(sb.user_attrs["sessions"])
    study.calibrate(space=sp, targets=tg, trials=6, study=tmp_path / "b.db", progress=False,
                    command="centipede calibrate --trials 6")
    again = study.load(tmp_path / "b.db").user_attrs["sessions"]
    assert len(again) == n and all(s["command"] is None for s in again)


# --- the CLI: bad input, missing optuna, a real study killed and resumed --------------

def _cli(*args, env=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "centipede", "calibrate", *args],
                          capture_output=True, text=True, timeout=timeout, cwd=ROOT,
                          env={**os.environ, **(env or {})})


@pytest.mark.parametrize("args, fragment", [
    (["--space", "nope.toml", "--targets", "x.toml"], "--space: file not found"),
    (SMOKE + ["--trials", "0"], "--trials: must be an integer in [1, 100000]"),
    (SMOKE + ["--sampler", "grid"], "--sampler: invalid choice"),
    (SMOKE + ["--prune", "hyperband"], "--prune: invalid choice"),
    (["--space", str(CAL / "smoke-targets.toml"), "--targets", str(CAL / "smoke-targets.toml")],
     "objective: unknown key"),
    (["--space", str(CAL / "smoke-space.toml"), "--targets", str(CAL / "space.toml")],
     "enqueue: unknown key; allowed: objective, grid, target"),
])
def test_cli_bad_input_is_one_line_exit_2(args, fragment, tmp_path, capsys):
    from centipede.cli import main
    try:
        code = main(["calibrate", *args, "--out", str(tmp_path / "o")])
    except SystemExit as exc:                   # argparse errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2, err
    assert fragment in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


def test_cli_without_optuna_says_what_to_install(tmp_path, capsys, monkeypatch):
    from centipede.cli import main
    monkeypatch.setitem(sys.modules, "optuna", None)          # import optuna fails
    assert main(["calibrate", *SMOKE, "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip() == (
        "centipede calibrate: error: needs optuna: pip install 'centipede[calibrate]'")
    assert not (tmp_path / "o").exists()


def test_a_second_driver_on_the_same_study_is_refused(tmp_path):
    from centipede.calibrate import study
    db = tmp_path / "s.db"
    with study._locked(db):
        with pytest.raises(study.StudyError, match=r"in use by a running centipede "
                                                   r"calibrate \(pid \d+\)"):
            with study._locked(db):
                pass


def _states(db: Path) -> dict[str, int]:
    if not db.exists():
        return {}
    con = sqlite3.connect(db, timeout=30)
    try:
        return dict(con.execute("SELECT state, COUNT(*) FROM trials GROUP BY state"))
    except sqlite3.OperationalError:
        return {}
    finally:
        con.close()


def _values(db: Path) -> dict[int, float]:
    con = sqlite3.connect(db, timeout=30)
    try:
        return dict(con.execute(
            "SELECT t.number, v.value FROM trials t JOIN trial_values v "
            "ON v.trial_id = t.trial_id WHERE t.state = 'COMPLETE'"))
    finally:
        con.close()


def test_smoke_study_killed_mid_run_resumes_without_losing_trials(tmp_path):
    out, db = tmp_path / "out", tmp_path / "study.db"
    args = SMOKE + ["--trials", "4", "--workers", "2", "--study", str(db), "--out", str(out),
                    "--quiet"]
    proc = subprocess.Popen([sys.executable, "-m", "centipede", "calibrate", *args],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.time() + 240
    try:
        while time.time() < deadline:
            s = _states(db)
            if s.get("COMPLETE", 0) >= 1 and s.get("RUNNING", 0) == 1:
                break
            assert proc.poll() is None, proc.stderr.read().decode()
            time.sleep(0.1)
        else:
            pytest.fail(f"no trial finished in time: {_states(db)}")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)   # the driver and its workers, mid-trial
        proc.wait()
    before = _values(db)
    in_flight = _states(db).get("RUNNING", 0)  # 1, unless that trial just finished
    assert before and in_flight <= 1
    r = _cli(*args)
    assert r.returncode == 0, r.stderr
    after = _values(db)
    s = _states(db)
    assert (s.get("COMPLETE") == 4 and s.get("FAIL", 0) == in_flight
            and "RUNNING" not in s), s
    assert all(after[n] == v for n, v in before.items())        # finished trials kept
    rows = list(csv.DictReader((out / "trials.csv").open()))
    assert len(rows) == 4 and {"number", "score", "physics.hip_scale",
                               "AC-beta3-leg8-walks-75@timestep"} <= set(rows[0])
    top = max(rows, key=lambda r: (float(r["score"]), -int(r["number"])))
    cfg = resolve(load_toml(out / "best.toml"))          # loadable as a run config
    assert cfg.physics.hip_scale == float(top["physics.hip_scale"])
    md = (out / "CALIBRATION.md").read_text()
    assert "finished trials: 4" in md and "AC-beta3-leg8-walks-75" in md
    assert (out / "best_so_far.png").stat().st_size > 0 and (out / "importances.png").exists()
    # once the total is reached the same command computes nothing and rewrites outputs
    (out / "trials.csv").unlink()
    r = _cli(*args, "--json")
    assert r.returncode == 0, r.stderr
    import json
    summary = json.loads(r.stdout)
    assert summary["complete"] == 4 and summary["computed_runs"] == 0
    assert (out / "trials.csv").exists() and _values(db) == after


def test_cmaes_and_random_samplers_run_within_the_space(tmp_path, monkeypatch):
    from centipede.calibrate import study
    monkeypatch.setattr(study, "evaluate", _fake_evaluate)
    sp = parse_space({"parameters": {"physics.hip_scale": {"low": 0.3, "high": 1.2},
                                     "physics.knee_scale": {"low": 0.1, "high": 0.5}}})
    tg = load_targets(CAL / "smoke-targets.toml")
    kinds = ["random"]
    try:
        import cmaes  # noqa: F401 - Optuna's CMA-ES needs it
        kinds.append("cmaes")
    except ImportError:
        with pytest.raises(study.StudyError, match="pip install cmaes"):
            study.calibrate(space=sp, targets=tg, trials=1, study=tmp_path / "c.db",
                            sampler="cmaes", progress=False)
    for kind in kinds:
        r = study.calibrate(space=sp, targets=tg, trials=5, study=tmp_path / f"{kind}.db",
                            sampler=kind, progress=False)
        assert r.complete == 5
        for t in study._complete(study.load(tmp_path / f"{kind}.db")):
            assert 0.3 <= t.params["physics.hip_scale"] <= 1.2
            assert 0.1 <= t.params["physics.knee_scale"] <= 0.5
    with pytest.raises(study.StudyError, match="--sampler: .* was created with sampler "
                                               "random"):
        study.calibrate(space=sp, targets=tg, trials=6, study=tmp_path / "random.db",
                        sampler="tpe", progress=False)


# --- pruning: a trial first scored on part of the findings grid ------------------------

GRID2 = {"grid": {"grid": "quick", "trials": 2},
         "target": [{"finding": "1.1"}, {"finding": "3.1"}]}


def _staged_evaluate(calls):
    """A synthetic objective whose partial score (grid trial 0 alone) is the full one
    less a little, so the pruner's decision is known from the parameter."""
    def ev(space, targets, values, **kw):
        calls.append((round(values["physics.hip_scale"], 12), targets.grid.trials))
        e = _fake_evaluate(space, targets, values)
        e.score -= 0.01 * (2 - targets.grid.trials)
        return e
    return ev


def _median(xs):
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def test_stages_are_the_first_grid_trials():
    from centipede.calibrate import study
    tg = parse_targets({**GRID2, "grid": {"grid": "quick", "trials": 3}})
    assert [t.grid.trials for t in study.stages(tg)] == [1, 2]
    assert all(t.targets == tg.targets for t in study.stages(tg))
    assert study.stages(parse_targets(GRID2 | {"grid": {"trials": 1}})) == []
    assert study.stages(load_targets(CAL / "smoke-targets.toml")) == []   # no findings


def test_pruned_trials_stop_below_the_median_and_count_as_finished(tmp_path, monkeypatch):
    from optuna.trial import TrialState
    from centipede.calibrate import study
    calls = []
    monkeypatch.setattr(study, "evaluate", _staged_evaluate(calls))
    sp = parse_space({"parameters": {"physics.hip_scale": {"low": 0.3, "high": 1.2}}})
    tg = parse_targets(GRID2)
    r = study.calibrate(space=sp, targets=tg, trials=12, study=tmp_path / "p.db",
                        out=tmp_path / "out", sampler="random", prune="median",
                        progress=False)
    st = study.load(tmp_path / "p.db")
    trials = sorted(st.get_trials(), key=lambda t: t.number)
    states = [t.state for t in trials]
    assert len(trials) == 12 and set(states) <= {TrialState.COMPLETE, TrialState.PRUNED}
    pruned = [t for t in trials if t.state == TrialState.PRUNED]
    assert pruned and r.pruned == len(pruned) and r.complete == 12 - len(pruned)
    for t in trials:                            # every trial reported its grid-trial-0 score
        assert set(t.intermediate_values) == {1}
        earlier = [u.intermediate_values[1] for u in trials
                   if u.number < t.number and u.state == TrialState.COMPLETE]
        below = len(earlier) >= study.PRUNE_MIN and t.intermediate_values[1] < _median(earlier)
        assert (t.state == TrialState.PRUNED) == below, t.number
    # a pruned trial was evaluated once (grid trial 0), a complete one twice
    assert [n for _, n in calls].count(1) == 12 and [n for _, n in calls].count(2) == r.complete
    rows = list(csv.DictReader(open(tmp_path / "out" / "trials.csv")))
    assert [row["state"] for row in rows] == [t.state.name.lower() for t in trials]
    assert all(row["pruned_after"] == "1" for row in rows if row["state"] == "pruned")
    md = (tmp_path / "out" / "CALIBRATION.md").read_text()
    assert f"finished trials: 12 ({r.complete} complete, {len(pruned)} pruned" in md


def test_pruning_switched_on_later_scores_the_earlier_trials_from_their_runs(tmp_path,
                                                                              monkeypatch):
    from optuna.trial import TrialState
    from centipede.calibrate import study
    calls = []
    monkeypatch.setattr(study, "evaluate", _staged_evaluate(calls))
    sp = parse_space({"parameters": {"physics.hip_scale": {"low": 0.3, "high": 1.2}}})
    tg = parse_targets(GRID2)
    study.calibrate(space=sp, targets=tg, trials=4, study=tmp_path / "q.db",
                    sampler="random", progress=False)
    assert [n for _, n in calls] == [2, 2, 2, 2]              # no stages without pruning
    first = [t.params for t in study._complete(study.load(tmp_path / "q.db"))]
    calls.clear()
    study.calibrate(space=sp, targets=tg, trials=10, study=tmp_path / "q.db",
                    sampler="random", prune="median", progress=False)
    st = study.load(tmp_path / "q.db")
    old = st.user_attrs[study.PARTIALS]
    assert sorted(old) == ["0", "1", "2", "3"]
    for t in sorted(st.get_trials(), key=lambda t: t.number)[:4]:
        assert t.params in first and t.state == TrialState.COMPLETE
        assert old[str(t.number)]["1"] == pytest.approx(
            1.0 - abs(t.params["physics.hip_scale"] - 0.8) - 0.01)
    assert [n for _, n in calls[:4]] == [1, 1, 1, 1]            # the backfill
    # the fifth trial can already be pruned: four complete trials have a stage score
    fifth = sorted(st.get_trials(), key=lambda t: t.number)[4]
    scores = [old[k]["1"] for k in old]
    assert (fifth.state == TrialState.PRUNED) == (fifth.intermediate_values[1] < _median(scores))
    # resuming at the total computes nothing, not even the backfill
    calls.clear()
    study.calibrate(space=sp, targets=tg, trials=10, study=tmp_path / "q.db",
                    sampler="random", prune="median", progress=False)
    assert calls == []
