#!/usr/bin/env bash
# Session 45's paired readings (addenda 40-43): run-for-run outcomes (sign test) and heading errors (Wilcoxon) of
# each steer_mean row against the row it is read against. From the repo root, with the venv active:
#   bash docs/results/steer_mean_2026-12-23/analyse.sh
set -euo pipefail
D=docs/results/steer_mean_2026-12-23
DEF=docs/results/amd_rerun_e2e_2026-12-18/table_om05_amd      # the default (session 23's AMD tables)
MA=docs/results/mirror_augment_2026-12-23/table_ma               # ma-a / ma-b (session 44)
GU=docs/results/pedestrian_guard_2026-12-22/table_gu_perpendicular.json.gz
MEG=docs/results/mirror_ensemble_2026-12-23/table_meg_perpendicular.json.gz
source docs/results/pair.sh
for sc in perpendicular parallel; do
    for arm in sm smw sms; do
        [ -f "$D/table_${arm}_$sc.json.gz" ] && pair "om05_${arm}_$sc" "$DEF"_$sc.json.gz "$D/table_${arm}_$sc.json.gz"
    done
    pair "sm_smw_$sc" "$D/table_sm_$sc.json.gz" "$D/table_smw_$sc.json.gz"
    [ -f "$D/table_sms_$sc.json.gz" ] && pair "sm_sms_$sc" "$D/table_sm_$sc.json.gz" "$D/table_sms_$sc.json.gz"
    for s in a b; do pair "ma${s}_sm${s}_$sc" "$MA${s}_$sc.json.gz" "$D/table_sm${s}_$sc.json.gz"; done
done
pair gu_smg_perpendicular "$GU" "$D/table_smg_perpendicular.json.gz"
pair meg_smg_perpendicular "$MEG" "$D/table_smg_perpendicular.json.gz"
pair sm_smg_perpendicular "$D/table_sm_perpendicular.json.gz" "$D/table_smg_perpendicular.json.gz"
for s in a b c d; do
    f="$D/table_sm${s}g_perpendicular.json.gz"
    [ -f "$D/table_sm${s}_perpendicular.json.gz" ] && pair "sm${s}_sm${s}g_perpendicular" "$D/table_sm${s}_perpendicular.json.gz" "$f"
    pair "smg_sm${s}g_perpendicular" "$D/table_smg_perpendicular.json.gz" "$f"
done
