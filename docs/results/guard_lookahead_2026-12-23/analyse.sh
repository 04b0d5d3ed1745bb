#!/usr/bin/env bash
# Session 48's paired readings (addenda 53-56): the guard's 2 m look-ahead (pedestrian_guard_lookahead_m) on the
# stack's four seeds' streets (smdgohl, smcgohl, smagohl, smbgohl against smdgoh, smcgoh, smagoh, smbgoh), the
# brake's 0.2 s reaction on top (smdgohlr against smdgohl), and the look-ahead under the lot-only ensemble
# (smdgohml, smcgohml against smdgohm, smcgohm). From the repo root, venv active:
#   bash docs/results/guard_lookahead_2026-12-23/analyse.sh
set -euo pipefail
D=docs/results/guard_lookahead_2026-12-23
PH=docs/results/park_hold_2026-12-23
source docs/results/pair.sh
pair smdgoh_smdgohl_parallel "$PH/table_smdgoh_parallel.json.gz" "$D/table_smdgohl_parallel.json.gz"
pair smdgohl_smdgohlr_parallel "$D/table_smdgohl_parallel.json.gz" "$D/table_smdgohlr_parallel.json.gz"
pair smcgoh_smcgohl_parallel "$PH/table_smcgoh_parallel.json.gz" "$D/table_smcgohl_parallel.json.gz"
pair smagoh_smagohl_parallel "$PH/table_smagoh_parallel.json.gz" "$D/table_smagohl_parallel.json.gz"
pair smbgoh_smbgohl_parallel "$PH/table_smbgoh_parallel.json.gz" "$D/table_smbgohl_parallel.json.gz"
pair smdgohm_smdgohml_perpendicular "$PH/table_smdgohm_perpendicular.json.gz" "$D/table_smdgohml_perpendicular.json.gz"
pair smcgohm_smcgohml_perpendicular "$PH/table_smcgohm_perpendicular.json.gz" "$D/table_smcgohml_perpendicular.json.gz"
# What each street row hit and where its failures are (slot 5's starts 3-5 are the planter's).
failures "$D"/table_*_parallel.json.gz
# The lot-only ensemble leaves the street alone: runs whose outcome, final pose or time differ (addendum 56).
same_runs "smdgohl vs smdgohml street" "$D/table_smdgohl_parallel.json.gz" "$D/table_smdgohml_parallel.json.gz"
# The ensemble and the look-ahead at seeds ma-a and ma-b (addendum 57), against session 47's lot rows without either.
pair smagoh_smagohml_perpendicular "$PH/table_smagoh_perpendicular.json.gz" "$D/table_smagohml_perpendicular.json.gz"
pair smbgoh_smbgohml_perpendicular "$PH/table_smbgoh_perpendicular.json.gz" "$D/table_smbgohml_perpendicular.json.gz"
