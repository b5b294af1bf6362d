"""SPEC §4's equations against hand-computed values."""

import math

import numpy as np
import pytest

from centipede import controller as ctl
from centipede import resolve


def _p(**kw):
    cfg = resolve(**{k: v for k, v in kw.items() if k in ("variant", "beta")})
    return ctl.params([cfg])


LENGTHS = np.array([[[0.9, 1.1], [0.8, 1.0]]])  # B=1, connections 0-1, (left, right)


def test_detectors_hand_values():
    a, c = ctl.detectors(LENGTHS, _p())
    # A_i = (R behind + R front) - (L behind + L front); missing neighbours are l_n = 1
    np.testing.assert_allclose(a[0], [0.2, 0.4, 0.2], atol=1e-12)
    # C_i = behind - front: segment 1's front muscles (0.8, 1.0) are the more contracted
    np.testing.assert_allclose(c[0], [0.0, 0.2, -0.2], atol=1e-12)


def test_contraction_sign_pulls_legs_to_stance():
    """Muscles in front contracted (C > 0) speed swing (0, pi) and slow stance (pi, 2pi)."""
    p = _p(variant="C")
    a = np.zeros((1, 3))
    c = np.array([[0.0, 0.5, 0.0]])
    theta = np.full((1, 3, 2), math.pi / 2)            # mid-swing
    assert np.all(ctl.phase_rate(theta, a, c, p)[0, 1] > math.pi)
    theta = np.full((1, 3, 2), 3 * math.pi / 2)        # mid-stance
    assert np.all(ctl.phase_rate(theta, a, c, p)[0, 1] < math.pi)


def test_phase_rate_hand_values():
    p = _p(variant="A+C")
    a = np.array([[0.0, 0.4, 0.0]])
    c = np.array([[0.0, 0.2, 0.0]])
    theta = np.zeros((1, 3, 2))
    theta[0, 1] = (math.pi / 2, 0.0)                    # left, right
    rate = ctl.phase_rate(theta, a, c, p)[0, 1]
    # right: pi + 4.5*0.4*cos(0) - 3.8*0.2*cos(0 + pi/2)
    assert rate[1] == pytest.approx(math.pi + 1.8)
    # left: pi - 4.5*0.4*cos(pi/2) - 3.8*0.2*cos(pi)
    assert rate[0] == pytest.approx(math.pi + 0.76)


@pytest.mark.parametrize("variant,sa,st", [("A", 4.5, 0.0), ("C", 0.0, 3.8), ("A+C", 4.5, 3.8)])
def test_variants_zero_the_unused_gain(variant, sa, st):
    p = _p(variant=variant)
    assert p[0, ctl.P_SIGMA_A] == sa and p[0, ctl.P_SIGMA_T] == st


def test_body_drive_reads_front_foot():
    p = _p(beta=2.0)
    force = np.zeros((1, 3, 2))
    force[0, 2, 0] = 100.0                               # segment 2's left foot
    drive = ctl.body_drive(force, p)
    assert drive.shape == (1, 2, 2)
    assert drive[0, 1, 0] == pytest.approx(2.0 * math.tanh(0.005 * 100.0))
    assert drive[0, 0, 0] == 0 and drive[0, 1, 1] == 0


def test_moving_average_over_window():
    p = _p(beta=2.0)
    n, w = 3, 20
    st = ctl.initial_state([0], n, w)
    force = np.full((1, n, 2), 200.0)
    length = np.ones((1, n - 1, 2))
    d = 2.0 * math.tanh(0.005 * 200.0)
    theta = st.theta
    for k in range(w):
        theta, muscle, _, _ = ctl.step(theta, st.history, st.total, st.held, k, force, length, p)
        if k == w // 2 - 1:
            np.testing.assert_allclose(muscle, 1.0 - d / 2, rtol=1e-12)
    np.testing.assert_allclose(muscle, 1.0 - d, rtol=1e-12)


def test_leg_targets_semantics():
    p = _p()
    theta = np.array([[[math.pi, 1.5 * math.pi]]])
    hip, knee = ctl.leg_targets(theta, p)
    a = math.radians(20)
    assert hip[0, 0, 0] == pytest.approx(-a)           # start of stance: leg forward
    assert knee[0, 0, 1] == pytest.approx(-a)          # mid-stance: foot pressed down
    assert hip[0, 0, 1] == pytest.approx(0.0, abs=1e-12)


def test_climb_fold_subtracts_from_foot():
    p = ctl.params([resolve(scenario="climb")])
    _, knee = ctl.leg_targets(np.zeros((1, 1, 2)), p)
    assert knee[0, 0, 0] == pytest.approx(-math.radians(115))


def test_phase_wraps_and_compiled_equals_python():
    p = _p(variant="A+C", beta=3.0)
    rng = np.random.default_rng(1)
    n = 6
    args = []
    for _ in range(2):
        st = ctl.initial_state([3], n, 20)
        args.append(st)
    force = rng.uniform(0, 300, (1, n, 2))
    length = rng.uniform(0.6, 1.2, (1, n - 1, 2))
    a = ctl.step(args[0].theta, args[0].history, args[0].total, args[0].held, 0, force, length, p)
    b = ctl.step.py_func(args[1].theta, args[1].history, args[1].total, args[1].held, 0, force, length, p)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12)
    assert np.all((a[0] >= 0) & (a[0] < 2 * math.pi))


def test_initial_phases_uniform_and_seeded():
    a = ctl.initial_state([7], 12, 20).theta
    b = ctl.initial_state([7], 12, 20).theta
    c = ctl.initial_state([8], 12, 20).theta
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert a.min() >= 0 and a.max() < 2 * math.pi


@pytest.mark.parametrize("hold", [False, True])
def test_foot_force_held_after_lift_off_only_when_asked(hold):
    """hold_force keeps a foot's last nonzero N through its swing; otherwise N drops."""
    cfg = resolve().replace(controller={"hold_force": hold})
    p = ctl.params([cfg])
    held = np.zeros((1, 2, 2))
    first = ctl.held_force(np.array([[[50.0, 0.0], [30.0, 20.0]]]), held, p)
    np.testing.assert_array_equal(first, [[[50.0, 0.0], [30.0, 20.0]]])
    lifted = ctl.held_force(np.array([[[0.0, 0.0], [0.0, 25.0]]]), held, p)
    want = [[[50.0, 0.0], [30.0, 25.0]]] if hold else [[[0.0, 0.0], [0.0, 25.0]]]
    np.testing.assert_array_equal(lifted, want)
    np.testing.assert_array_equal(held, [[[50.0, 0.0], [30.0, 25.0]]])
