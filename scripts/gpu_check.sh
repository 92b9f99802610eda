#!/usr/bin/env bash
# On a machine with an NVIDIA GPU: the MuJoCo Warp backend's tests with their physics on the GPU,
# then `scheetah bench --backend warp --device cuda` at 4096 and 16384 robots, into out/. With
# torch's CPU build (what setup.sh installs) the networks of the benchmark's training row stay on
# the CPU; install a CUDA build of torch 2.13.0 into .venv to time them on the GPU too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
mkdir -p out
SCHEETAH_TEST_DEVICE=cuda .venv/bin/python -m pytest -q tests/test_warp.py 2>&1 | tee out/gpu-tests.log
for n in 4096 16384; do
  .venv/bin/scheetah bench --backend warp --device cuda --num-envs "$n" --json "out/bench-warp-$n.json"
done
