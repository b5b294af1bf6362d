"""Per-run figures tell the truth: footfall from recorded contact, phases circular."""

import math

import numpy as np

from centipede import plots

T, N = 600, 6


def _ts() -> dict:
    """Phases say stance half the time; the feet touch only while the force is > 0, on
    a pattern unrelated to the phase."""
    t = np.arange(T) * 0.02
    phase = np.mod(math.pi * t[:, None] + np.arange(N)[None, :], 2 * math.pi)
    force = np.zeros((T, N))
    force[::7, 2] = 3.0
    force[:, 4] = 1e-3
    return {"t": t, "phase_left": phase, "phase_right": np.mod(phase + math.pi, 2 * math.pi),
            "foot_force_left": force, "foot_force_right": np.zeros((T, N))}


def test_footfall_is_drawn_from_recorded_contact():
    ts = _ts()
    t, rows = plots.gait_rows(ts, last=10.0)
    keep = ts["t"] >= ts["t"][-1] - 10.0 + 1e-9
    assert np.array_equal(t, ts["t"][keep])
    (name, _, on), (name2, _, st) = rows
    assert name == "contact" and name2 == "phase stance"
    assert np.array_equal(on["left"], ts["foot_force_left"][keep] > 0)
    assert not on["right"].any()                      # no force, no contact...
    assert st["right"].mean() > 0.4                   # ...whatever the phase says
    assert np.array_equal(st["left"], ts["phase_left"][keep] > math.pi)
    _, only = plots.gait_rows(ts, phase=False)
    assert [r[0] for r in only] == ["contact"]
    no_force = {k: v for k, v in ts.items() if not k.startswith("foot_force")}
    _, fallback = plots.gait_rows(no_force, phase=False)
    assert [r[0] for r in fallback] == ["phase stance"]


def test_footfall_legend_survives_a_title(tmp_path):
    fig = plots.footfall_figure(_ts(), title="walk, A+C, beta 2, seed 0: in_phase")
    texts = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    assert any("contact force > 0" in x for x in texts)
    assert any("phase stance" in x for x in texts) and any("white" in x for x in texts)
    assert fig._suptitle.get_text().startswith("walk")
    assert plots.footfall(_ts(), tmp_path / "f.png", title="x").stat().st_size > 1000


def test_phase_plot_draws_antiphase_as_flat_line_at_pi(tmp_path):
    ts = _ts()
    rng = np.random.default_rng(0)
    ts["phase_left"] = np.mod(ts["phase_right"] + math.pi + rng.uniform(-0.4, 0.4, (T, N)),
                              2 * math.pi)
    fig = plots.phase_figure(ts)
    cpd = fig.axes[1].get_lines()[0].get_ydata()      # the CPD panel's mean line
    cpd = cpd[np.isfinite(cpd)]
    assert len(cpd) >= T and np.all(np.abs(np.abs(cpd) - math.pi) < 0.4)
    from centipede import measures
    linear, _ = measures.phase_stats(measures.cpd(ts["phase_left"], ts["phase_right"]))
    assert np.mean(np.abs(linear)) < 2.5              # what the linear mean would draw
    t, y = plots._no_wrap_jumps(ts["t"], np.where(np.arange(T) % 2, math.pi - 1e-3,
                                                  -math.pi + 1e-3))
    assert np.isnan(y).sum() == T - 1                 # every wrap is broken, none drawn
    assert plots.phase_differences(ts, tmp_path / "p.png").stat().st_size > 1000
