#!/usr/bin/env bash
# Refresh requirements.lock: the exact versions of every runtime and test dependency
# (transitive ones included) that the project is tested with.
#
#   bash tools/refresh-lock.sh        # then: rerun the tests, the phenomena and the bench
#
# It installs the project with all its extras into a fresh virtual environment, letting pip
# choose the newest versions that pyproject.toml allows, except for the deliberate pins in
# tools/lock-pins.txt (the physics engine: a MuJoCo release can change the gaits that
# emerge, so it moves only after the phenomena tests have been rerun under it), and writes
# `pip freeze` of that environment. Upgrading is a deliberate step: commit the new lock
# together with the figures measured under it (see the README's Development section).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install --quiet '.[test,slurm]' -r tools/lock-pins.txt
{
  echo "# Exact versions the project is tested with (Python $("$tmp/venv/bin/python" -c \
    'import platform; print(platform.python_version())'), Linux x86_64)."
  echo "# Written by tools/refresh-lock.sh; install with: pip install -c requirements.lock '.[test]'"
  "$tmp/venv/bin/python" -m pip freeze --exclude centipede | LC_ALL=C sort -f -t= -k1,1
} > requirements.lock
echo "wrote requirements.lock ($(grep -vc '^#' requirements.lock) packages)"
