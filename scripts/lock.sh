#!/usr/bin/env bash
# Regenerate requirements.lock: every package an install of mantra[all] needs, transitive
# dependencies, build tools (pip, setuptools, wheel) and dev tools (ruff, mypy, pytest)
# included, pinned to one version each. Run it after editing a dependency in
# pyproject.toml (tests/test_lock.py fails until the two agree), then commit both files.
#
#   bash scripts/lock.sh            # resolve again from pyproject.toml, keeping the pins
#                                   # that still satisfy it (pip-compile's default)
#   bash scripts/lock.sh --upgrade  # move every pin to the newest allowed release
#
# The lock is resolved for CPython 3.11 on Linux x86_64 with torch's CPU build
# (torch==2.13.0+cpu; `learn` declares torch==2.13.0).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${VENV:-.venv}
if [ ! -x "$VENV/bin/pip-compile" ]; then
  echo "[lock] $VENV/bin/pip-compile not found: run 'make setup' first (it installs pip-tools" \
       "from the current lock)" >&2
  exit 2
fi
"$VENV/bin/pip-compile" pyproject.toml --extra all --allow-unsafe --strip-extras \
  --no-emit-index-url --no-emit-find-links --no-emit-trusted-host \
  --output-file requirements.lock --quiet "$@"
# the self-reference of the `all` extra (mantra @ file:///this/checkout) is not a pin
python3 - <<'PY'
import re
p = "requirements.lock"
s = open(p).read()
s = re.sub(r"^mantra @ .*\n(    #.*\n)*", "", s, flags=re.M)
open(p, "w").write(s)
PY
echo "[lock] wrote requirements.lock ($(grep -c '==' requirements.lock) pins)"
