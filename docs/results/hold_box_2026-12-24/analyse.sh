#!/usr/bin/env bash
# Session 50's paired readings of the park hold's heading bound (addenda 60 and 61): each row against its base.
# From the repo root, venv active:
#   bash docs/results/hold_box_2026-12-24/analyse.sh
set -euo pipefail
D=docs/results/hold_box_2026-12-24
GL=docs/results/guard_lookahead_2026-12-23
L=docs/results/lane_end_round_2026-12-24
source docs/results/pair.sh
# Addendum 60: park_hold_yaw_deg 1.5 from the first step (street).
pair mrds_mrdsh_parallel "$L/table_mrds_parallel.json.gz" "$D/table_mrdsh_parallel.json.gz"
pair mrcs_mrcsh_parallel "$L/table_mrcs_parallel.json.gz" "$D/table_mrcsh_parallel.json.gz"
pair smdgohl_smdgohlh_parallel "$GL/table_smdgohl_parallel.json.gz" "$D/table_smdgohlh_parallel.json.gz"
pair smcgohl_smcgohlh_parallel "$GL/table_smcgohl_parallel.json.gz" "$D/table_smcgohlh_parallel.json.gz"
