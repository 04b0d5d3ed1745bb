#!/usr/bin/env bash
# One-time set-up on a fresh machine: a Python 3.12 virtual environment in .venv with the project installed
# (editable) and its dev tools. Safe to re-run: an existing .venv is reused and pip only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  # .python-version selects 3.12 under pyenv; any python3.12 on PATH works too.
  PY=$(command -v python3.12 || command -v python3 || command -v python)
  "$PY" - <<'PYEOF'
import sys
if sys.version_info < (3, 12):
    sys.exit(f"Python >= 3.12 is required (LeRobot 0.6.1), found {sys.version.split()[0]}. Install 3.12 (pyenv install 3.12).")
PYEOF
  "$PY" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
.venv/bin/python -m pip install -q -e ".[dev]"
