#!/usr/bin/env bash
# Session 52's paired readings of the speed-limit rows (addenda 67 and 68), each against the row without the change.
# From the repo root, venv active:
#   bash docs/results/slow_zone_2026-12-24/analyse.sh
set -euo pipefail
D=docs/results/slow_zone_2026-12-24
GL=docs/results/guard_lookahead_2026-12-23
E=docs/results/deep_ensemble_2026-12-24
source docs/results/pair.sh
# Addendum 67: the limit everywhere, against the stack without it.
pair smdgohl_smdgohls_parallel "$GL/table_smdgohl_parallel.json.gz" "$D/table_smdgohls_parallel.json.gz"
pair smcgohl_smcgohls_parallel "$GL/table_smcgohl_parallel.json.gz" "$D/table_smcgohls_parallel.json.gz"
pair edc_edcs_parallel "$E/table_edc_parallel.json.gz" "$D/table_edcs_parallel.json.gz"
# Addendum 68: the limit off within 1.5 m of the slot centre, against the stack and against the limit everywhere.
for s in d c; do
  if [ -f "$D/table_sm${s}gohlsg_parallel.json.gz" ]; then
    pair "sm${s}gohl_sm${s}gohlsg_parallel" "$GL/table_sm${s}gohl_parallel.json.gz" "$D/table_sm${s}gohlsg_parallel.json.gz"
    pair "sm${s}gohls_sm${s}gohlsg_parallel" "$D/table_sm${s}gohls_parallel.json.gz" "$D/table_sm${s}gohlsg_parallel.json.gz"
  fi
done
# Where each street row's failures are.
failures "$GL/table_smdgohl_parallel.json.gz" "$GL/table_smcgohl_parallel.json.gz" "$D"/table_*_parallel.json.gz
