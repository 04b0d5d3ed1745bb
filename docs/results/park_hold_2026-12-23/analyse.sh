#!/usr/bin/env bash
# Session 47's paired readings (addenda 49-50): the park hold on smdgo (smdgoh) and smcgo (smcgoh); the mirror
# ensemble (smdgohm) and the pedal-aware obstacle brake (smdgohp) on smdgoh. From the repo root, venv active:
#   bash docs/results/park_hold_2026-12-23/analyse.sh
set -euo pipefail
D=docs/results/park_hold_2026-12-23
OB=docs/results/obstacle_brake_2026-12-23
source docs/results/pair.sh
pair smdgo_smdgoh_perpendicular "$OB/table_smdgo_perpendicular.json.gz" "$D/table_smdgoh_perpendicular.json.gz"
pair smdgo_smdgoh_parallel "$OB/table_smdgo_parallel.json.gz" "$D/table_smdgoh_parallel.json.gz"
pair smcgo_smcgoh_parallel "$OB/table_smcgo_parallel.json.gz" "$D/table_smcgoh_parallel.json.gz"
for f in "$D/table_smdgohm_perpendicular.json.gz" "$D/table_smdgohp_parallel.json.gz"; do
    [ -f "$f" ] || continue
    case "$f" in
        *smdgohm*) pair smdgoh_smdgohm_perpendicular "$D/table_smdgoh_perpendicular.json.gz" "$f" ;;
        *smdgohp*) pair smdgoh_smdgohp_parallel "$D/table_smdgoh_parallel.json.gz" "$f" ;;
    esac
done
