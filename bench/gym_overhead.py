"""The Gymnasium vector env's own cost per control step, next to the runner's (docs/gym.md,
Many worlds): both step the same 8 walking runs of 10 s with MuJoCo's physics replaced by
a no-op, so that only the controller, sensing, bookkeeping (and, for the env, the
observation, reward, info and policy) are timed, in CPU microseconds per step of 8 worlds.

    python bench/gym_overhead.py
"""

import time

import mujoco.batch

import centipede.gym as cg
from centipede import resolve, sim

CFG = resolve(duration=10.0)
RUNS = [CFG.replace(sim={"seed": s}) for s in range(8)]


def episode() -> None:
    env = cg.CentipedeVectorEnv(8, config=CFG)
    obs, _ = env.reset(seed=0)
    policy = cg.PaperController(env)
    policy.reset(seed=0)
    while True:
        obs, _, term, trunc, _ = env.step(policy(obs))
        if (term | trunc).all():
            return


if __name__ == "__main__":
    episode()                                    # compile and cache first
    sim.run_batch(RUNS, record="tail")
    mujoco.batch.Batch.step = lambda self, ids=None, nstep=1, stage=0: None
    steps = CFG.sim.steps
    for _ in range(3):
        c0 = time.process_time()
        sim.run_batch(RUNS, record="tail")
        c1 = time.process_time()
        episode()
        c2 = time.process_time()
        print(f"per step of 8 worlds without physics: runner {(c1 - c0) / steps * 1e6:.0f} us,"
              f" vector env + PaperController {(c2 - c1) / steps * 1e6:.0f} us")
