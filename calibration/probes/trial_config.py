"""Any trial's setting of a calibration study as a config file, read from the study
file (the space's fixed overrides and the trial's parameters at full precision), for
trials that are not the study's best: a pruned trial worth checking on three trials, or
one whose phenomena are worth counting over ten seeds. Nothing is simulated.

    python calibration/probes/trial_config.py calibration/studies/findings2-pgs/study.db 17

prints the values of calibration/findings2-pgs-trial17.toml (and 20: trial20.toml); the
comments in those files are written by hand.
"""

from __future__ import annotations

import argparse

import optuna
import tomli_w

from centipede.calibrate.outputs import setting


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study", help="the study's SQLite file")
    p.add_argument("trial", type=int, help="trial number")
    a = p.parse_args()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.load_study(study_name=None, storage=f"sqlite:///{a.study}")
    trial = next((t for t in study.get_trials(deepcopy=False) if t.number == a.trial), None)
    if trial is None or not trial.params:
        raise SystemExit(f"trial: no trial {a.trial} with parameters in {a.study}")
    print(tomli_w.dumps(setting(study, trial)), end="")


if __name__ == "__main__":
    main()
