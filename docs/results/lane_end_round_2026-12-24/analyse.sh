#!/usr/bin/env bash
# Paired readings of sessions 49 (addendum 58) and 50 (addendum 59, at the end): the lane-end DAgger round's recipe rows (mlcs, mlds: ml-c, ml-d under
# the stack with the lot-only ensemble) against the same stack on ma-c / ma-d (street: smcgohl, smdgohl; lot:
# smcgohml, smdgohml). From the repo root, venv active:
#   bash docs/results/lane_end_round_2026-12-24/analyse.sh
set -euo pipefail
D=docs/results/lane_end_round_2026-12-24
GL=docs/results/guard_lookahead_2026-12-23
source docs/results/pair.sh
pair smdgohl_mlds_parallel "$GL/table_smdgohl_parallel.json.gz" "$D/table_mlds_parallel.json.gz"
pair smcgohl_mlcs_parallel "$GL/table_smcgohl_parallel.json.gz" "$D/table_mlcs_parallel.json.gz"
pair smdgohml_mlds_perpendicular "$GL/table_smdgohml_perpendicular.json.gz" "$D/table_mlds_perpendicular.json.gz"
pair smcgohml_mlcs_perpendicular "$GL/table_smcgohml_perpendicular.json.gz" "$D/table_mlcs_perpendicular.json.gz"
# Where each street row's failures are (slot 5's starts 3-5 are the planter's), and slot 5's parks out of 128.
failures "$GL/table_smcgohl_parallel.json.gz" "$GL/table_smdgohl_parallel.json.gz" "$D"/table_*_parallel.json.gz
# Session 50 (addendum 59): the same round with the re-planning labeller (mrcs, mrds), against the same baselines
# and against mlcs / mlds.
pair smdgohl_mrds_parallel "$GL/table_smdgohl_parallel.json.gz" "$D/table_mrds_parallel.json.gz"
pair smcgohl_mrcs_parallel "$GL/table_smcgohl_parallel.json.gz" "$D/table_mrcs_parallel.json.gz"
pair smdgohml_mrds_perpendicular "$GL/table_smdgohml_perpendicular.json.gz" "$D/table_mrds_perpendicular.json.gz"
pair smcgohml_mrcs_perpendicular "$GL/table_smcgohml_perpendicular.json.gz" "$D/table_mrcs_perpendicular.json.gz"
pair mlds_mrds_parallel "$D/table_mlds_parallel.json.gz" "$D/table_mrds_parallel.json.gz"
pair mlcs_mrcs_parallel "$D/table_mlcs_parallel.json.gz" "$D/table_mrcs_parallel.json.gz"
pair mlds_mrds_perpendicular "$D/table_mlds_perpendicular.json.gz" "$D/table_mrds_perpendicular.json.gz"
pair mlcs_mrcs_perpendicular "$D/table_mlcs_perpendicular.json.gz" "$D/table_mrcs_perpendicular.json.gz"
failures "$D/table_mrcs_parallel.json.gz" "$D/table_mrds_parallel.json.gz"
