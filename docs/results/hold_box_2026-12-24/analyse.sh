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
# Addendum 61: the 1.5 deg bound from step 200 on only (street; the lot row below).
pair mrds_mrdsl_parallel "$L/table_mrds_parallel.json.gz" "$D/table_mrdsl_parallel.json.gz"
pair smdgohl_smdgohll_parallel "$GL/table_smdgohl_parallel.json.gz" "$D/table_smdgohll_parallel.json.gz"
pair smdgohlh_smdgohll_parallel "$D/table_smdgohlh_parallel.json.gz" "$D/table_smdgohll_parallel.json.gz"
pair smdgohml_smdgohmll_perpendicular "$GL/table_smdgohml_perpendicular.json.gz" "$D/table_smdgohmll_perpendicular.json.gz"
# Addendum 62: the obstacle brake's 0.2 s reaction on mrdsl (street).
pair mrdsl_mrdslr_parallel "$D/table_mrdsl_parallel.json.gz" "$D/table_mrdslr_parallel.json.gz"
# Where the street rows' failures are.
failures "$L/table_mrds_parallel.json.gz" "$D/table_mrdsl_parallel.json.gz" "$D/table_mrdslr_parallel.json.gz" "$D/table_smdgohlh_parallel.json.gz"
