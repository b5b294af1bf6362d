"""The Gymnasium environments (centipede.gym): API, exact reproduction, spaces, vector
env and autoreset, the missing-extra message, rendering."""

import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import centipede  # noqa: E402
import centipede.gym as cg  # noqa: E402
from centipede import ConfigError, measures, resolve, sim  # noqa: E402

WALK, CLIMB = "centipede/Walk-v0", "centipede/Climb-v0"
# a climb that holds on to the vertical pole (bench's climb case)
HOLDS = dict(leg_length=1.5, incline=90.0)
HOLDS_POLICY = dict(variant="C", beta=0.0)


def episode(env, policy, seed):
    obs, info = env.reset(seed=seed)
    policy.reset(seed=seed)
    steps = 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        steps += 1
        if terminated or truncated:
            return info, steps


@pytest.mark.parametrize("env_id", [WALK, CLIMB])
def test_check_env(env_id):
    env = gym.make(env_id, duration=0.5)
    with warnings.catch_warnings():
        # unbounded Boxes (positions, forces, velocities) are what the world allows
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id, flat, settings, seed", [
    (WALK, dict(duration=4.0, leg_length=6.0), dict(variant="A+C", beta=2.0), 3),
    (CLIMB, dict(duration=4.0, **HOLDS), HOLDS_POLICY, 1),
])
def test_paper_controller_reproduces_centipede_run(env_id, flat, settings, seed):
    env = gym.make(env_id, **flat)
    policy = cg.PaperController(env, **settings)
    info, steps = episode(env, policy, seed)
    scenario = "walk" if env_id == WALK else "climb"
    ref = centipede.simulate(scenario=scenario, seed=seed, **flat, **settings).summary
    assert info["distance"] == ref["distance"]          # to the bit
    assert info["height_gain"] == ref["height_gain"]
    assert steps == resolve(scenario=scenario, **flat).sim.steps
    s = info["summary"]
    assert s["status"] == ref["status"] == "ok" and s["distance"] == ref["distance"]
    assert s["pattern"] == ref["pattern"]
    for key in ("ipd_mean", "cpd_mean", "undulation_mean", "segment_length_std"):
        assert s[key] == pytest.approx(ref[key], abs=1e-9)
    # the same episode again: same seed, same result
    again, _ = episode(env, policy, seed)
    assert again["distance"] == info["distance"]


def test_a_fall_ends_where_centipede_run_stops():
    env = gym.make(CLIMB, duration=10.0)             # default calibration: falls off
    info, steps = episode(env, cg.PaperController(env), 2)
    ref = centipede.simulate(scenario="climb", duration=10.0, seed=2).summary
    assert ref["status"] == "fell" and info["status"] == "fell"
    assert info["reason"] == ref["reason"]
    assert steps * 0.02 == pytest.approx(ref["simulated"])
    assert info["distance"] == ref["distance"]


def test_controller_settings_belong_to_the_policy():
    with pytest.raises(ConfigError, match="beta"):
        gym.make(WALK, beta=2.0)
    with pytest.raises(ConfigError, match="scenario"):
        gym.make(WALK, scenario="climb")
    env = gym.make(WALK, duration=1.0)
    with pytest.raises(ConfigError, match="controller.beta"):
        cg.PaperController(env, beta=20.0)
    with pytest.raises(ConfigError, match="controller.bogus"):
        cg.PaperController(env, bogus=1)
    with pytest.raises(ConfigError, match="controller.alpha_leg"):
        cg.PaperController(env, alpha_leg=80.0)       # its targets would leave the box
    with pytest.raises(ConfigError, match="reward"):
        gym.make(WALK, reward="speed")


def test_config_file_and_controller_table(tmp_path):
    path = tmp_path / "run.toml"
    path.write_text("[body]\nsegments = 6\n[controller]\nbeta = 1.0\n[sim]\nduration = 2.0\n")
    env = gym.make(WALK, config=str(path))
    assert env.unwrapped.config.body.segments == 6
    assert env.action_space.shape == (cg.action_size(6),) == (34,)
    policy = cg.PaperController(env)                  # beta from the [controller] table
    assert policy.config.controller.beta == 1.0
    info, _ = episode(env, policy, 0)
    ref = centipede.simulate(str(path), seed=0).summary
    assert info["distance"] == ref["distance"]


def test_foot_pressure_sensor_observed_and_reproduced(tmp_path):
    # body.foot_sensor "pressure": the observation's foot force is the normal force in
    # [..., 0] and zeros after it, and the paper's controller on it is the runner's
    path = tmp_path / "run.toml"
    path.write_text('[body]\nsegments = 6\nfoot_sensor = "pressure"\n[sim]\nduration = 2.0\n')
    env = gym.make(WALK, config=str(path))
    obs, _ = env.reset(seed=0)
    for _ in range(20):
        obs, *_ = env.step(env.action_space.sample() * 0)
    assert (obs["foot_force"][..., 1:] == 0).all() and (obs["foot_force"][..., 0] > 0).any()
    info, _ = episode(env, cg.PaperController(env), 0)
    assert info["distance"] == centipede.simulate(str(path), seed=0).summary["distance"]


def test_spaces_documented_and_bounded():
    env = gym.make(CLIMB, duration=1.0, **HOLDS)
    u = env.unwrapped
    n = u.segments
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (6 * n - 2,), np.float64)
    obs_space = env.observation_space
    assert set(obs_space.spaces) == set(cg.OBSERVATION)
    assert obs_space["muscle_length"].shape == (n - 1, 2)
    assert obs_space["foot_force"].shape == (n, 2, 3)
    assert obs_space["leg_angle"].shape == obs_space["leg_velocity"].shape == (n, 2, 2)
    assert obs_space["trunk_position"].shape == (n, 3)
    assert obs_space["trunk_orientation"].shape == (n, 4)
    assert all(s.dtype == np.float64 for s in obs_space.spaces.values())

    # the documented scaling
    a = np.zeros(6 * n - 2)
    parts = cg.split_action(a, n)
    parts["hip"][3, 1] = 0.5
    parts["foot"][2, 0] = -0.25
    parts["muscle"][4, 1] = 0.75
    t = u.targets(a)
    fold = np.radians(u.config.scenario.fold)
    scale = cg.ACTION_SCALE
    assert u.action_scale == scale == {"hip": 1.0, "foot": 1.0, "muscle": 2.0}
    assert t["hip"][3, 1] == 0.5 * scale["hip"] and t["hip"][0, 0] == 0.0
    assert t["foot"][2, 0] == -0.25 * scale["foot"] - fold and t["foot"][0, 0] == -fold
    assert t["muscle"][4, 1] == u.config.body.pitch + 0.75 * scale["muscle"]

    # observations stay in the space; the paper's actions stay in the box
    policy = cg.PaperController(env, **HOLDS_POLICY)
    obs, _ = env.reset(seed=0)
    policy.reset(seed=0)
    times = []
    for _ in range(50):
        assert obs_space.contains(obs)
        action = policy(obs)
        assert env.action_space.contains(action)
        times.append(float(obs["time"][0]))
        obs, *_ = env.step(action)
    assert np.allclose(np.diff(times), 0.02)
    # nothing constant: the creature moves and reads its feet
    assert np.ptp(obs["trunk_position"]) > 0 and np.any(obs["foot_force"] != 0)


def test_action_scale_is_configurable_and_exact():
    with pytest.raises(ConfigError, match="action_scale.muscle"):
        gym.make(WALK, action_scale={"muscle": 3.0})        # not a power of two
    with pytest.raises(ConfigError, match="action_scale.knee"):
        gym.make(WALK, action_scale={"knee": 1.0})
    flat = dict(duration=2.0)
    with pytest.raises(ConfigError, match="alpha_leg"):
        cg.PaperController(gym.make(WALK, action_scale={"hip": 0.25}, **flat))  # 14.3 deg
    env = gym.make(WALK, action_scale={"muscle": 4.0, "hip": 0.5}, **flat)
    assert env.unwrapped.action_scale == {"hip": 0.5, "foot": 1.0, "muscle": 4.0}
    info, _ = episode(env, cg.PaperController(env), 0)
    assert info["distance"] == centipede.simulate(seed=0, **flat).summary["distance"]


def test_paper_actions_stay_in_the_box_over_the_papers_beta_range():
    # long legs press hardest; at beta 3.1 the contraction nears 3.1, so muscle scale 4
    env = cg.CentipedeVectorEnv(2, duration=4.0, leg_length=8.75,
                                action_scale={"muscle": 4.0})
    policy = cg.PaperController(env, beta=3.1)
    obs, _ = env.reset(seed=0)
    policy.reset(seed=0)
    for _ in range(200):
        action = policy(obs)
        assert env.action_space.contains(action)
        obs, *_ = env.step(action)


def test_random_policy_runs_and_reports():
    env = gym.make(WALK, duration=2.0, ctrl_cost_weight=0.01)
    env.action_space.seed(0)
    obs, info = env.reset(seed=0)
    assert info["distance"] == 0.0 and info["status"] == "ok"
    total = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        total += reward
        if terminated or truncated:
            break
    assert np.isfinite(total)
    for key in ("time", "distance", "height_gain") + cg.MEASURES:
        assert key in info
    assert info["summary"]["status"] in ("ok", "unstable")


def _paper_episode(**kw):
    """The paper's controller for one 2-s episode, seed 0: (summed reward, last info)."""
    env = gym.make(WALK, duration=2.0, **kw)
    policy = cg.PaperController(env)
    obs, _ = env.reset(seed=0)
    policy.reset(seed=0)
    total = 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        if terminated or truncated:
            return total, info


def test_distance_reward_sums_to_the_distance():
    total, info = _paper_episode(reward="distance")
    assert total == pytest.approx(info["distance"], rel=1e-9)
    # "progress" (along the heading) of the same episode: about the distance walked
    progress, info = _paper_episode()
    assert 0.5 * info["distance"] < progress < 1.5 * info["distance"]


def test_per_step_measures_agree_with_the_measures_module():
    env = cg.CentipedeVectorEnv(3, duration=1.0)
    policy = cg.PaperController(env)
    obs, _ = env.reset(seed=0)
    policy.reset(seed=0)
    w = env._w
    for _ in range(30):
        rows = w.k % w.rec.size
        phases = policy.phases.copy()
        obs, _, _, _, info = env.step(policy(obs))
        ref = measures.per_step(sim._Recorder.arrays(w.rec.buf[rows, np.arange(3)],
                                                     np.zeros(3)))
        for key in cg.MEASURES:
            np.testing.assert_allclose(info[key], ref[key], rtol=0, atol=1e-12)
    # the commanded phases are the paper controller's own (alpha_leg == alpha_foot)
    theta = w.rec.buf[rows, np.arange(3), :, sim.REC_THETA:sim.REC_THETA + 2]
    assert np.allclose(measures.wrap(theta - phases), 0.0, atol=1e-12)


def test_vector_env_matches_run_batch_and_autoresets():
    b, flat = 3, dict(duration=1.0)
    env = gym.make_vec(WALK, num_envs=b, **flat)
    assert env.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert env.action_space.shape == (b, cg.action_size(12))
    policy = cg.PaperController(env)
    obs, info = env.reset(seed=0)
    first = {k: v.copy() for k, v in obs.items()}
    policy.reset(seed=0)
    for _ in range(50):
        obs, reward, term, trunc, info = env.step(policy(obs))
    assert trunc.all() and not term.any() and info["_summary"].all()
    ref = sim.run_batch([resolve(seed=s, **flat) for s in range(b)], record="tail")
    assert list(info["distance"]) == [r.summary["distance"] for r in ref]
    assert [s["distance"] for s in info["summary"]] == list(info["distance"])
    # next step: every world starts again from the start state, rewards 0
    obs, reward, term, trunc, info = env.step(policy(obs))
    assert not (term | trunc).any() and np.all(reward == 0.0)
    assert np.all(info["time"] == 0.0) and np.all(info["distance"] == 0.0)
    for k, v in first.items():
        np.testing.assert_array_equal(obs[k], v)
    # and the policy restarts each world with new phases, stepping on
    obs, reward, term, trunc, info = env.step(policy(obs))
    assert np.all(info["time"] == 0.02) and np.all(np.isfinite(reward))
    env.close()


def test_vector_env_worlds_end_apart():
    """A world that falls is reset on its own; the others step on (the rigid body, which
    falls off the pole within seconds, seed 2 first)."""
    env = cg.CentipedeVectorEnv(2, scenario="climb", duration=10.0, body_model="rigid")
    policy = cg.PaperController(env)
    obs, _ = env.reset(seed=[2, 1])
    policy.reset(seed=[2, 1])
    ended = None
    for k in range(200):
        obs, reward, term, trunc, info = env.step(policy(obs))
        if term.any():
            ended = k
            break
    assert ended is not None and info["_reason"].any()
    i = int(np.flatnonzero(term)[0])
    assert info["status"][i] == "fell" and "lost the pole" in info["reason"][i]
    obs, _, _, _, info = env.step(policy(obs))
    assert info["time"][i] == 0.0 and info["time"][1 - i] > 0.0


def test_missing_gymnasium_says_what_to_install():
    code = ("import sys; sys.modules['gymnasium'] = None\n"
            "try:\n    import centipede.gym\n"
            "except ImportError as e:\n    print(e)\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "centipede.gym needs Gymnasium: pip install 'centipede[gym]'"


def test_render_rgb_array():
    from centipede import video
    try:
        video.backend()
    except video.VideoError as exc:
        pytest.skip(f"no offscreen OpenGL: {exc}")
    env = gym.make(WALK, duration=0.2, render_mode="rgb_array", render_size=(160, 120))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8 and frame.std() > 0
    env.step(env.action_space.sample())
    assert env.render().shape == (120, 160, 3)
    env.close()


def test_human_render_without_display_is_one_line(monkeypatch):
    from centipede import video
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    env = cg.CentipedeEnv(scenario="walk", duration=0.2, render_mode="human")
    env.reset(seed=0)
    with pytest.raises(video.VideoError, match="no display"):
        env.render()


def test_bench_gym_plumbing():
    from centipede import bench
    r = bench.gym_throughput(resolve(duration=0.5), batch=2, repeat=1)
    assert r["distances_equal"] is True
    assert r["vector_env_ratio"] > 0 and r["vector_env_ratio_cpu"] > 0


def test_bench_gym_cli_json():
    import json
    p = subprocess.run([sys.executable, "-m", "centipede", "bench", "--gym", "--json",
                        "--repeat", "1", "--duration", "0.2"], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for name in ("walk", "climb"):
        assert out[name]["distances_equal"] is True
        assert out[name]["batch_size"] == 8 and out[name]["vector_env_ratio"] > 0
