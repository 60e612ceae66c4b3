#!/usr/bin/env bash
# Set up everything mantra needs on a fresh Debian machine: system libraries, a virtual
# environment in .venv and the package with all extras. Idempotent: re-running it is quick.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
VENV=${VENV:-.venv}
# open3d needs these at run time; pybullet/sapien need libgl/egl to import
APT_PKGS="libusb-1.0-0 libgl1 libgomp1 libegl1"

missing=""
for p in $APT_PKGS; do
  dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "[bootstrap] installing Debian packages:$missing"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi

# the browser tests (pytest -m browser) open exported 3-D pages in headless Chromium
if [ ! -x /usr/bin/chromium ]; then
  echo "[bootstrap] installing Debian package: chromium (for the browser tests)"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi

if [ ! -x "$VENV/bin/python" ] || [ ! -x "$VENV/bin/pip" ]; then
  echo "[bootstrap] creating virtual environment $VENV"
  # ensurepip once failed here on a fresh clone and passed when re-run: try twice
  if ! "$PY" -m venv "$VENV"; then
    echo "[bootstrap] creating $VENV failed; removing it and trying once more"
    rm -rf "$VENV"
    "$PY" -m venv "$VENV"
  fi
fi

stamp="$VENV/.mantra-installed"
# reinstall when the dependency declarations or the lock change
want=$(cat pyproject.toml setup.py requirements.lock | sha1sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "[bootstrap] installing mantra with extras [all], every package pinned by requirements.lock"
  rm -rf ./*.egg-info  # a stale one in the source root hides newly added entry points
  log="$VENV/pip-install.log"
  # 1. the build tools at their locked versions, 2. mantra and everything it needs, built
  # with those tools (no isolated build environment, which would take the newest setuptools),
  # 3. a check that what is installed is exactly the lock
  { "$VENV/bin/python" -m pip install -c requirements.lock pip setuptools wheel &&
    "$VENV/bin/python" -m pip install --no-build-isolation -c requirements.lock -e ".[all]" &&
    "$VENV/bin/python" scripts/check_lock.py --installed; } > "$log" 2>&1 ||
    { tail -n 40 "$log"; echo "[bootstrap] pip install failed; full log in $log"; exit 1; }
  echo "$want" > "$stamp"
fi
