"""How the Gymnasium env's default muscle action scale was chosen (docs/gym.md, Action).

For muscle scales 2 and 4 (powers of two, so that actions map to targets exactly):
1. the largest |action| the paper's controller emits at beta 3.1 (the top of the paper's
   sweep) over 20 s, 4 seeds, for long and short legs, a heavy trunk and a 60-degree climb:
   <= 1 means its actions stay in the action space;
2. how many of 4 random-policy walks of 100 s (action_space.sample(), seed 0) stay stable.

    python bench/gym_action_scale.py
"""

import numpy as np

import centipede.gym as cg

CONDITIONS = [("walk", {"leg_length": 8.75}), ("walk", {"leg_length": 1.0}),
              ("walk", {"trunk_mass": 3.78}),
              ("climb", {"leg_length": 1.5, "incline": 60.0})]


def paper_max_action(scale: float, scenario: str, flat: dict) -> float:
    env = cg.CentipedeVectorEnv(4, scenario=scenario, duration=20.0,
                                action_scale={"muscle": scale}, **flat)
    policy = cg.PaperController(env, beta=3.1)
    obs, _ = env.reset(seed=0)
    policy.reset(seed=0)
    worst, done = 0.0, np.zeros(4, dtype=bool)
    while not done.all():
        action = policy(obs)
        worst = max(worst, float(np.abs(action[~done]).max()))
        obs, _, term, trunc, _ = env.step(action)
        done |= term | trunc
    return worst


def random_stable(scale: float, duration: float = 100.0) -> tuple[int, list[str]]:
    env = cg.CentipedeVectorEnv(4, duration=duration, action_scale={"muscle": scale})
    env.action_space.seed(0)
    env.reset(seed=0)
    status, done = [None] * 4, np.zeros(4, dtype=bool)
    while not done.all():
        _, _, term, trunc, info = env.step(env.action_space.sample())
        for i in np.flatnonzero((term | trunc) & ~done):
            status[i] = f"{info['status'][i]} at {info['time'][i]:g} s"
        done |= term | trunc
    return sum(s.startswith("ok") for s in status), status


if __name__ == "__main__":
    for scale in (2.0, 4.0):
        print(f"muscle scale {scale:g}")
        for scenario, flat in CONDITIONS:
            print(f"  paper beta 3.1 {scenario} {flat}: max |action| "
                  f"{paper_max_action(scale, scenario, flat):.3f}")
        ok, status = random_stable(scale)
        print(f"  random policy, 4 walks of 100 s: {ok} stable ({'; '.join(status)})")
