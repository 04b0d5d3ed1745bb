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
    for s in d c e; do against $L smt${s}gohml smt${s}gohmlsg parallel; done
    for s in d c e; do against $E smd2gohl smt${s}gohmlsg parallel; done
    failures $L/table_smtdgohml_parallel.json.gz $D/table_smtdgohmlsg_parallel.json.gz \
      $L/table_smtcgohml_parallel.json.gz $D/table_smtcgohmlsg_parallel.json.gz \
      $L/table_smtegohml_parallel.json.gz $D/table_smtegohmlsg_parallel.json.gz ;;
  lot_e)
    against $E smd2gohml smtegohml perpendicular ;;
  mu_street)
    against $L smtdgohml smudgohml parallel; against $L smtcgohml smucgohml parallel
    against $E smd2gohl smudgohml parallel; against $E smc2gohl smucgohml parallel
    failures $L/table_smtdgohml_parallel.json.gz $D/table_smudgohml_parallel.json.gz \
      $L/table_smtcgohml_parallel.json.gz $D/table_smucgohml_parallel.json.gz ;;
  mu_lot)
    against $L smtdgohml smudgohml perpendicular; against $L smtcgohml smucgohml perpendicular
    against $E smd2gohml smudgohml perpendicular; against $S smc2gohml smucgohml perpendicular ;;
  eudc)  # addendum 83 (descriptive): the ensemble against its members, and session 51's edc
    against $D smudgohml eudc parallel; against $D smucgohml eudc parallel
    against docs/results/deep_ensemble_2026-12-24 edc eudc parallel
    failures $D/table_eudc_parallel.json.gz ;;
esac
