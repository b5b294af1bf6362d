"""Start-up latency of the command line against a bare Python with argparse.

    python bench/cli_latency.py [--repeat 15] [--json]

Runs, interleaved so that machine load hits all alike, `python -c "import argparse"`,
`python -m centipede --help`, `python -m centipede run --help` and
`python -c "import centipede"`, and prints the median wall time of each and its ratio to
the bare one (the target: --help and run --help within 5x). Ratios within one run are
what to compare; absolute times move with the machine's load.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

CASES = {
    "bare": ["-c", "import argparse"],
    "help": ["-m", "centipede", "--help"],
    "run_help": ["-m", "centipede", "run", "--help"],
    "import": ["-c", "import centipede"],
}


def measure(repeat: int) -> dict:
    times = {k: [] for k in CASES}
    for _ in range(repeat):
        for name, args in CASES.items():
            t0 = time.perf_counter()
            subprocess.run([sys.executable, *args], capture_output=True, check=True)
            times[name].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    return {"repeat": repeat, "median_s": med,
            "ratio_to_bare": {k: med[k] / med["bare"] for k in CASES if k != "bare"}}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=15)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()
    r = measure(args.repeat)
    if args.json:
        print(json.dumps(r))
    else:
        for k, v in r["median_s"].items():
            ratio = r["ratio_to_bare"].get(k)
            print(f"{k:9s} {v * 1000:7.1f} ms" + (f"  {ratio:4.1f}x bare" if ratio else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
