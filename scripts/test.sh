#!/usr/bin/env bash
# Set up (if needed) and run the default test suite: everything not marked slow, offline.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export HF_HUB_OFFLINE=1 MPLBACKEND=Agg SDL_VIDEODRIVER=dummy
.venv/bin/python -m pytest "$@"
