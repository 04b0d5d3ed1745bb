#!/usr/bin/env bash
# Session 56: addendum 81 (sg on the 3,000-step networks, street; mt-e's lot) and addendum 82 (the second stage,
# mu-d / mu-c), against session 55's rows and the 1,000-step rows; `analyse.sh sg`, `analyse.sh lot_e`,
# `analyse.sh mu_street`, `analyse.sh mu_lot`; addendum 83's ensemble eudc: `analyse.sh eudc`. Output in analyse.out.
cd /work/main && source .venv/bin/activate
D=docs/results/slow_long_2026-12-24; L=docs/results/long_finetune_2026-12-24; E=docs/results/expert_limit_2026-12-24
S=docs/results/shipped_stack_2026-12-24
source docs/results/pair.sh
case "$1" in
  sg)
    for s in d c e; do
      pair smt${s}gohml_smt${s}gohmlsg_parallel $L/table_smt${s}gohml_parallel.json.gz $D/table_smt${s}gohmlsg_parallel.json.gz
    done
    for s in d c e; do
      pair smd2gohl_smt${s}gohmlsg_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smt${s}gohmlsg_parallel.json.gz
    done
    failures $L/table_smtdgohml_parallel.json.gz $D/table_smtdgohmlsg_parallel.json.gz \
      $L/table_smtcgohml_parallel.json.gz $D/table_smtcgohmlsg_parallel.json.gz \
      $L/table_smtegohml_parallel.json.gz $D/table_smtegohmlsg_parallel.json.gz ;;
  lot_e)
    pair smd2gohml_smtegohml_perpendicular $E/table_smd2gohml_perpendicular.json.gz $D/table_smtegohml_perpendicular.json.gz ;;
  mu_street)
    pair smtdgohml_smudgohml_parallel $L/table_smtdgohml_parallel.json.gz $D/table_smudgohml_parallel.json.gz
    pair smtcgohml_smucgohml_parallel $L/table_smtcgohml_parallel.json.gz $D/table_smucgohml_parallel.json.gz
    pair smd2gohl_smudgohml_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smudgohml_parallel.json.gz
    pair smc2gohl_smucgohml_parallel $E/table_smc2gohl_parallel.json.gz $D/table_smucgohml_parallel.json.gz
    failures $L/table_smtdgohml_parallel.json.gz $D/table_smudgohml_parallel.json.gz \
      $L/table_smtcgohml_parallel.json.gz $D/table_smucgohml_parallel.json.gz ;;
  mu_lot)
    pair smtdgohml_smudgohml_perpendicular $L/table_smtdgohml_perpendicular.json.gz $D/table_smudgohml_perpendicular.json.gz
    pair smtcgohml_smucgohml_perpendicular $L/table_smtcgohml_perpendicular.json.gz $D/table_smucgohml_perpendicular.json.gz
    pair smd2gohml_smudgohml_perpendicular $E/table_smd2gohml_perpendicular.json.gz $D/table_smudgohml_perpendicular.json.gz
    pair smc2gohml_smucgohml_perpendicular $S/table_smc2gohml_perpendicular.json.gz $D/table_smucgohml_perpendicular.json.gz ;;
  eudc)  # addendum 83 (descriptive): the ensemble against its members, and session 51's edc
    pair smudgohml_eudc_parallel $D/table_smudgohml_parallel.json.gz $D/table_eudc_parallel.json.gz
    pair smucgohml_eudc_parallel $D/table_smucgohml_parallel.json.gz $D/table_eudc_parallel.json.gz
    pair edc_eudc_parallel docs/results/deep_ensemble_2026-12-24/table_edc_parallel.json.gz $D/table_eudc_parallel.json.gz
    failures $D/table_eudc_parallel.json.gz ;;
esac
