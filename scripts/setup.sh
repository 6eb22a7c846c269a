#!/usr/bin/env bash
# Creates .venv in the checkout (Python 3.11) and installs exo_rl with its dev tools into it.
# Idempotent: reinstalls only when pyproject.toml changed since the last install.
set -euo pipefail
cd "$(dirname "$0")/.."

py="${PYTHON:-}"
if [ -z "$py" ]; then
  if command -v python3.11 >/dev/null 2>&1; then py=python3.11; else py=python3; fi
fi
if ! "$py" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
  echo "exo_rl needs Python 3.11; '$py' is $("$py" --version 2>&1). Set PYTHON=/path/to/python3.11." >&2
  exit 1
fi
# Offscreen rendering (MUJOCO_GL=egl) needs Mesa's EGL from Debian's packages; the test of
# render_mode="human" opens its window on a virtual screen (xvfb).
# The sweeps' test of a shared study starts a throwaway PostgreSQL server (postgresql).
debian_packages="libegl1 libegl-mesa0 libgl1-mesa-dri xvfb postgresql"
if command -v dpkg >/dev/null 2>&1 && ! dpkg -s $debian_packages >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "[setup] installing $debian_packages (rendering, PostgreSQL)"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $debian_packages >/dev/null
  else
    echo "[setup] note: install $debian_packages for rendering, PostgreSQL and their tests (needs root)" >&2
  fi
fi
# A venv whose creation was interrupted has a python but no pip: make it again.
if [ ! -x .venv/bin/python ] || ! .venv/bin/python -m pip --version >/dev/null 2>&1; then
  echo "[setup] creating .venv with $("$py" --version)"
  "$py" -m venv --clear .venv
fi
stamp=.venv/.exo_rl-install-stamp
want="$(sha256sum pyproject.toml | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "[setup] installing exo_rl and its dependencies into .venv"
  .venv/bin/python -m pip install --quiet --disable-pip-version-check -e '.[dev]'
  echo "$want" > "$stamp"
fi
