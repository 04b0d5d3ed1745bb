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
# Addendum 69: edcsg against edc and edcs (street); smcgohmlsg against smcgohml (lot).
pair edc_edcsg_parallel "$E/table_edc_parallel.json.gz" "$D/table_edcsg_parallel.json.gz"
pair edcs_edcsg_parallel "$D/table_edcs_parallel.json.gz" "$D/table_edcsg_parallel.json.gz"
[ -f "$D/table_smcgohmlsg_perpendicular.json.gz" ] && pair smcgohml_smcgohmlsg_perpendicular \
  "$GL/table_smcgohml_perpendicular.json.gz" "$D/table_smcgohmlsg_perpendicular.json.gz"
# Addendum 71: smdgohmlsg against smdgohml (lot).
[ -f "$D/table_smdgohmlsg_perpendicular.json.gz" ] && pair smdgohml_smdgohmlsg_perpendicular \
  "$GL/table_smdgohml_perpendicular.json.gz" "$D/table_smdgohmlsg_perpendicular.json.gz"
# Addendum 70: the other two seeds with the limit and the radius, against their rows without it.
for s in a b; do
  [ -f "$D/table_sm${s}gohlsg_parallel.json.gz" ] && pair "sm${s}gohl_sm${s}gohlsg_parallel" \
    "$GL/table_sm${s}gohl_parallel.json.gz" "$D/table_sm${s}gohlsg_parallel.json.gz"
done
# Where each street row's failures are.
failures "$GL"/table_sm?gohl_parallel.json.gz "$E/table_edc_parallel.json.gz" "$D"/table_*_parallel.json.gz
