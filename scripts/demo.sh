#!/usr/bin/env bash
# Set up (if needed) and run the main job on the embedded default: no download of data or weights, no account.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export HF_HUB_OFFLINE=1
.venv/bin/parking-demo "$@"
