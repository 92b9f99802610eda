#!/usr/bin/env bash
# Sets up everything scheetah needs, idempotently: the system libraries for offscreen rendering
# (EGL, Mesa), a virtual environment in .venv with Python 3.11 or newer, torch's CPU build and the
# package with its pinned dependencies. Run from anywhere; a second run that has nothing to do takes
# a second.
set -euo pipefail
cd "$(dirname "$0")/.."

# 1. System libraries: MuJoCo's offscreen renderer needs EGL with Mesa's software driver; the
#    viewer of `scheetah play` is tested on a virtual display (Xvfb).
missing=()
for pkg in libegl1 libegl-mesa0 libgl1-mesa-dri libglvnd0 xvfb xauth; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if ((${#missing[@]})); then
  echo "setup: installing system packages: ${missing[*]}"
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# 2. Python virtual environment: 3.11 or newer, python3.11 first (the version the tests run on).
python=""
for candidate in "${PYTHON:-}" python3.11 python3; do
  if [ -n "$candidate" ] && command -v "$candidate" >/dev/null 2>&1 \
     && "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] < (3, 11))'; then
    python="$candidate"; break
  fi
done
[ -n "$python" ] || { echo "setup: error: Python 3.11 or newer is needed (set PYTHON=/path/to/python3)" >&2; exit 2; }
[ -x .venv/bin/python ] || "$python" -m venv .venv

# 3. Packages, reinstalled only when pyproject.toml changed. torch is named first and pinned so
#    that pip takes the CPU build rather than resolving an unpinned multi-GB CUDA build.
stamp=.venv/.scheetah-installed
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing Python packages into .venv (first time: a few minutes)"
  quiet() { grep -v -e '^WARNING: Location' -e '^$' || true; }
  .venv/bin/python -m pip install -q torch==2.13.0 2>&1 | quiet
  .venv/bin/python -m pip install -q -e '.[dev]' 2>&1 | quiet
  echo "$want" > "$stamp"
fi
.venv/bin/python -c 'import mujoco, torch, scheetah' || { echo "setup: error: the install is broken; delete .venv and rerun" >&2; exit 1; }
echo "setup: ready (.venv/bin/scheetah)"
