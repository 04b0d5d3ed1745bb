#!/usr/bin/env bash
# Session 57: addendum 84 (mx-d / mx-c: the default's data plus expert lane-end demonstrations from close starts)
# against the 1,000-step rows of the same recipe (the data the only change) and the 3,000-step rows;
# `analyse.sh street`, `analyse.sh lot`; addendum 85 (mv-d / mv-c: a 1,000-step stage on the 3,000-step networks on the
# same data) against the networks they start from, the 6,000-step rows and the 1,000-step rows: `analyse.sh stage`,
# `analyse.sh stage_lot`. Output in analyse.out.
cd /work/main && source .venv/bin/activate
D=docs/results/lane_close_2026-12-24; L=docs/results/long_finetune_2026-12-24; E=docs/results/expert_limit_2026-12-24
S=docs/results/shipped_stack_2026-12-24; U=docs/results/slow_long_2026-12-24
source docs/results/pair.sh
case "$1" in
  street)
    against $E smd2gohl smxdgohml parallel; against $E smc2gohl smxcgohml parallel
    against $L smtdgohml smxdgohml parallel; against $L smtcgohml smxcgohml parallel
    failures $E/table_smd2gohl_parallel.json.gz $D/table_smxdgohml_parallel.json.gz \
      $E/table_smc2gohl_parallel.json.gz $D/table_smxcgohml_parallel.json.gz ;;
  lot)
    against $E smd2gohml smxdgohml perpendicular; against $S smc2gohml smxcgohml perpendicular ;;
  stage)
    against $L smtdgohml smvdgohml parallel; against $L smtcgohml smvcgohml parallel
    against $U smudgohml smvdgohml parallel; against $U smucgohml smvcgohml parallel
    against $E smd2gohl smvdgohml parallel; against $E smc2gohl smvcgohml parallel
    failures $L/table_smtdgohml_parallel.json.gz $D/table_smvdgohml_parallel.json.gz \
      $L/table_smtcgohml_parallel.json.gz $D/table_smvcgohml_parallel.json.gz ;;
  stage_lot)
    against $L smtdgohml smvdgohml perpendicular; against $L smtcgohml smvcgohml perpendicular
    against $E smd2gohml smvdgohml perpendicular; against $S smc2gohml smvcgohml perpendicular ;;
esac
