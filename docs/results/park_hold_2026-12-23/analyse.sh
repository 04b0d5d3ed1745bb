#!/usr/bin/env bash
# Session 47's paired readings (addenda 49-51): the park hold on smdgo (smdgoh), smcgo (smcgoh); the mirror
# ensemble (smdgohm) and the pedal-aware obstacle brake (smdgohp) on smdgoh; the stack's seeds ma-a (smagoh) and
# ma-b (smbgoh) against their rows without the brake and the hold. From the repo root, venv active:
#   bash docs/results/park_hold_2026-12-23/analyse.sh
set -euo pipefail
D=docs/results/park_hold_2026-12-23
OB=docs/results/obstacle_brake_2026-12-23
SM=docs/results/steer_mean_2026-12-23
SR=docs/results/steer_reverse_2026-12-23
source docs/results/pair.sh
pair smdgo_smdgoh_perpendicular "$OB/table_smdgo_perpendicular.json.gz" "$D/table_smdgoh_perpendicular.json.gz"
pair smdgo_smdgoh_parallel "$OB/table_smdgo_parallel.json.gz" "$D/table_smdgoh_parallel.json.gz"
pair smcgo_smcgoh_parallel "$OB/table_smcgo_parallel.json.gz" "$D/table_smcgoh_parallel.json.gz"
pair smcg_smcgoh_perpendicular "$SM/table_smcg_perpendicular.json.gz" "$D/table_smcgoh_perpendicular.json.gz"
pair smdgoh_smdgohp_parallel "$D/table_smdgoh_parallel.json.gz" "$D/table_smdgohp_parallel.json.gz"
pair smdgoh_smdgohm_perpendicular "$D/table_smdgoh_perpendicular.json.gz" "$D/table_smdgohm_perpendicular.json.gz"
pair smag_smagoh_perpendicular "$SM/table_smag_perpendicular.json.gz" "$D/table_smagoh_perpendicular.json.gz"
pair smbg_smbgoh_perpendicular "$SM/table_smbg_perpendicular.json.gz" "$D/table_smbgoh_perpendicular.json.gz"
pair smbg_smbgoh_parallel "$SR/table_smbg_parallel.json.gz" "$D/table_smbgoh_parallel.json.gz"
pair smcgoh_smcgohm_perpendicular "$D/table_smcgoh_perpendicular.json.gz" "$D/table_smcgohm_perpendicular.json.gz"
# The lot-only ensemble leaves the street alone: runs whose outcome, final pose or time differ (addendum 52).
same_runs "smdgoh vs smdgohm street" "$D/table_smdgoh_parallel.json.gz" "$D/table_smdgohm_parallel.json.gz"
