#!/usr/bin/env bash
# Session 46's paired readings of addendum 45: smr (steer_mean in reverse gear only) against the default and sm,
# and the recipe's street under gu's rule (smg, smbg) against sm / smb alone. From the repo root, venv active:
#   bash docs/results/steer_reverse_2026-12-23/analyse.sh
set -euo pipefail
D=docs/results/steer_reverse_2026-12-23
SM=docs/results/steer_mean_2026-12-23
DEF=docs/results/amd_rerun_e2e_2026-12-18/table_om05_amd      # the default (session 23's AMD tables)
source docs/results/pair.sh
for sc in perpendicular parallel; do
    pair "om05_smr_$sc" "${DEF}_$sc.json.gz" "$D/table_smr_$sc.json.gz"
    pair "sm_smr_$sc" "$SM/table_sm_$sc.json.gz" "$D/table_smr_$sc.json.gz"
done
pair sm_smg_parallel "$SM/table_sm_parallel.json.gz" "$D/table_smg_parallel.json.gz"
pair smb_smbg_parallel "$SM/table_smb_parallel.json.gz" "$D/table_smbg_parallel.json.gz"
# Timeouts (Fisher) of smr's lot against the default's:
python -m lerobot_parkformer.benchmark.compare "${DEF}_perpendicular.json.gz" "$D/table_smr_perpendicular.json.gz" \
    | grep -E "^\| (SR|TR) "
