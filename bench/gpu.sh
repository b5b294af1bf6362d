#!/usr/bin/env bash
# The GPU measurement of the MuJoCo Warp backend, in a few minutes on a fresh machine with
# an NVIDIA GPU and this repository copied onto it:
#   1. installs the project with the gpu and test extras into a fresh virtual environment,
#      at the versions of requirements.lock;
#   2. runs tests/test_warp.py on the GPU (CENTIPEDE_WARP_DEVICE);
#   3. times `centipede bench --backend warp` at 1024, 4096 and 8192 worlds of the default
#      12-segment walker (world-steps/s, 100-s evaluations/s, the full Experiment 1 grid's
#      estimated time) and writes its JSON;
#   4. with SLICE=1, also sweeps one trial of the full Experiment 1 grid (3072 runs of
#      100 s) on the GPU: a measured tenth of the full grid.
# Everything lands in OUT_DIR: versions.json, nvidia-smi.txt, test_warp.txt,
# bench-warp.json (and sweep-slice.txt, exp1-slice.db with SLICE=1).
#
#   bash bench/gpu.sh OUT_DIR
#
# Environment:
#   WHEELS=dir   install offline from a wheelhouse (pip --no-index --find-links dir). A GPU
#                machine without internet needs one, made where the package index is
#                reachable, with the GPU machine's Python version (the lock's, 3.11):
#                  pip download -d wheels -c requirements.lock '.[gpu,test]' \
#                      'setuptools>=69' wheel
#   DEVICE       Warp device (default cuda:0)
#   WORLDS       world counts for the bench (default 1024,4096,8192)
#   DURATION     simulated seconds per bench world (default 10; the rates are per
#                world-step, so 100-s evaluations/s follow from them)
#   SLICE=1      also run the Experiment 1 slice (4)
#   VENV         where to make the virtual environment (default OUT_DIR/venv)
# Warp's kernel cache goes to OUT_DIR/warp-cache (WARP_CACHE_PATH), so a second run on the
# same machine skips the CUDA compilation.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="${1:?usage: bench/gpu.sh OUT_DIR}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
DEVICE="${DEVICE:-cuda:0}"
WORLDS="${WORLDS:-1024,4096,8192}"
DURATION="${DURATION:-10}"
VENV="${VENV:-$OUT/venv}"
export WARP_CACHE_PATH="$OUT/warp-cache"
t0=$(date +%s)
stamp() { echo "gpu.sh: $1 ($(( $(date +%s) - t0 )) s)"; }

python3 -m venv "$VENV"
. "$VENV/bin/activate"
if [ -n "${WHEELS:-}" ]; then
  pip install --quiet --no-index --find-links "$WHEELS" -c requirements.lock '.[gpu,test]'
else
  pip install --quiet -c requirements.lock '.[gpu,test]'
fi
stamp "installed"
nvidia-smi > "$OUT/nvidia-smi.txt" 2>&1 || echo "gpu.sh: nvidia-smi failed" >&2
python - "$DEVICE" > "$OUT/versions.json" <<'PY'
import json, platform, sys
import mujoco, mujoco_warp, warp as wp
from centipede import warp_backend
dev = warp_backend.check_device(sys.argv[1])
print(json.dumps({"device": dev, "device_name": wp.get_device(dev).name,
                  "mujoco": mujoco.__version__, "mujoco_warp": mujoco_warp.__version__,
                  "warp": wp.config.version, "python": platform.python_version(),
                  "cuda_driver": wp.get_cuda_driver_version()}))
PY
stamp "versions: $(cat "$OUT/versions.json")"

# the tests first: they compile (and cache) every kernel on the GPU
CENTIPEDE_WARP_DEVICE="$DEVICE" python -m pytest -q tests/test_warp.py 2>&1 \
  | tee "$OUT/test_warp.txt" | tail -3 || true
stamp "tests done"

centipede bench --backend warp --device "$DEVICE" --worlds "$WORLDS" --duration "$DURATION" \
  --json > "$OUT/bench-warp.json"
python - "$OUT/bench-warp.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
for w in r["worlds"].values():
    print(f"  {w['worlds']:6d} worlds: {w['world_steps_per_s']:12.0f} world-steps/s "
          f"({w['world_steps_per_s_loop']:.0f} stepping alone), "
          f"{w['evals_100s_per_s']:8.2f} 100-s evaluations/s")
print(f"  full Exp. 1 grid ({r['exp1_full_grid_runs']} runs): "
      f"{r['exp1_full_grid_s'] / 60:.1f} min on {r['device_name']}")
PY
stamp "bench done"

if [ "${SLICE:-0}" = 1 ]; then
  # one trial of the full grid: 32 leg lengths x 32 betas x 3 variants, 100 s each
  { time centipede sweep leg-length --grid full --trials 1 --backend warp --device "$DEVICE" \
      --store "$OUT/exp1-slice.db" --quiet ; } > "$OUT/sweep-slice.txt" 2>&1 || true
  tail -4 "$OUT/sweep-slice.txt"
  stamp "slice done"
fi
