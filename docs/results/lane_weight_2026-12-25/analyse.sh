#!/usr/bin/env bash
# Session 59: addendum 89 (my-d / my-c: session 57's lane-end set weighted 3x in mv's stage) against mv-d / mv-c
# (primary), the 3,000-step rows and the 1,000-step rows (the ship rule's reading): `analyse.sh street`,
# `analyse.sh lot`. Output in analyse.out. Run after copying the tables (`copy` below) into this folder.
cd /work/main && source .venv/bin/activate
D=docs/results/lane_weight_2026-12-25; E=docs/results/expert_limit_2026-12-24; V=docs/results/lane_close_2026-12-24
T=docs/results/long_finetune_2026-12-24
source docs/results/pair.sh
case "$1" in
  copy) copy_rows "smydgohml smycgohml" "my-d my-c" ;;
  street)
    against $V smvdgohml smydgohml parallel; against $V smvcgohml smycgohml parallel
    pooled smvdgohml_smydgohml_parallel smvcgohml_smycgohml_parallel
    against $T smtdgohml smydgohml parallel; against $T smtcgohml smycgohml parallel
    pooled smtdgohml_smydgohml_parallel smtcgohml_smycgohml_parallel
    against $E smd2gohl smydgohml parallel; against $E smc2gohl smycgohml parallel
    pooled smd2gohl_smydgohml_parallel smc2gohl_smycgohml_parallel
    failures $V/table_smvdgohml_parallel.json.gz $D/table_smydgohml_parallel.json.gz \
      $V/table_smvcgohml_parallel.json.gz $D/table_smycgohml_parallel.json.gz
    starts5 $V/table_smvdgohml_parallel.json.gz $D/table_smydgohml_parallel.json.gz \
      $V/table_smvcgohml_parallel.json.gz $D/table_smycgohml_parallel.json.gz ;;
  lot)
    against $V smvdgohml smydgohml perpendicular; against $V smvcgohml smycgohml perpendicular
    pooled smvdgohml_smydgohml_perpendicular smvcgohml_smycgohml_perpendicular ;;
esac
