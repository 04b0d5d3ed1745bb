#!/usr/bin/env bash
# Session 51's paired readings of the deep ensemble rows (addenda 63-65), each against its base or its members.
# From the repo root, venv active:
#   bash docs/results/deep_ensemble_2026-12-24/analyse.sh
set -euo pipefail
D=docs/results/deep_ensemble_2026-12-24
GL=docs/results/guard_lookahead_2026-12-23
L=docs/results/lane_end_round_2026-12-24
source docs/results/pair.sh
# How seed-specific the street's failures are (the reason for addendum 63).
python "$D/overlap.py" "$GL"/table_sm?gohl_parallel.json.gz "$L"/table_mr?s_parallel.json.gz
# Addendum 63: edc (ma-d + ma-c) against each member's own row, street and lot.
pair smdgohl_edc_parallel "$GL/table_smdgohl_parallel.json.gz" "$D/table_edc_parallel.json.gz"
pair smcgohl_edc_parallel "$GL/table_smcgohl_parallel.json.gz" "$D/table_edc_parallel.json.gz"
pair smdgohml_edc_perpendicular "$GL/table_smdgohml_perpendicular.json.gz" "$D/table_edc_perpendicular.json.gz"
pair smcgohml_edc_perpendicular "$GL/table_smcgohml_perpendicular.json.gz" "$D/table_edc_perpendicular.json.gz"
# Addenda 64 and 65: more members (e4, edr) and the brake's 0.2 s reaction (edcr), against edc.
for row in e4 edr edcr; do
  [ -f "$D/table_${row}_parallel.json.gz" ] && pair "edc_${row}_parallel" "$D/table_edc_parallel.json.gz" "$D/table_${row}_parallel.json.gz"
done
# Addendum 66 (confirmatory): eab (ma-a + ma-b) against its better member (smbgohl) and against smagohl.
pair smbgohl_eab_parallel "$GL/table_smbgohl_parallel.json.gz" "$D/table_eab_parallel.json.gz"
pair smagohl_eab_parallel "$GL/table_smagohl_parallel.json.gz" "$D/table_eab_parallel.json.gz"
# Where each street row's failures are.
failures "$GL/table_smdgohl_parallel.json.gz" "$D"/table_e*_parallel.json.gz
