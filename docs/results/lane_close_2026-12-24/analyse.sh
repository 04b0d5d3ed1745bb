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
    pair smd2gohl_smxdgohml_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smxdgohml_parallel.json.gz
    pair smc2gohl_smxcgohml_parallel $E/table_smc2gohl_parallel.json.gz $D/table_smxcgohml_parallel.json.gz
    pair smtdgohml_smxdgohml_parallel $L/table_smtdgohml_parallel.json.gz $D/table_smxdgohml_parallel.json.gz
    pair smtcgohml_smxcgohml_parallel $L/table_smtcgohml_parallel.json.gz $D/table_smxcgohml_parallel.json.gz
    failures $E/table_smd2gohl_parallel.json.gz $D/table_smxdgohml_parallel.json.gz \
      $E/table_smc2gohl_parallel.json.gz $D/table_smxcgohml_parallel.json.gz ;;
  lot)
    pair smd2gohml_smxdgohml_perpendicular $E/table_smd2gohml_perpendicular.json.gz $D/table_smxdgohml_perpendicular.json.gz
    pair smc2gohml_smxcgohml_perpendicular $S/table_smc2gohml_perpendicular.json.gz $D/table_smxcgohml_perpendicular.json.gz ;;
  stage)
    pair smtdgohml_smvdgohml_parallel $L/table_smtdgohml_parallel.json.gz $D/table_smvdgohml_parallel.json.gz
    pair smtcgohml_smvcgohml_parallel $L/table_smtcgohml_parallel.json.gz $D/table_smvcgohml_parallel.json.gz
    pair smudgohml_smvdgohml_parallel $U/table_smudgohml_parallel.json.gz $D/table_smvdgohml_parallel.json.gz
    pair smucgohml_smvcgohml_parallel $U/table_smucgohml_parallel.json.gz $D/table_smvcgohml_parallel.json.gz
    pair smd2gohl_smvdgohml_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smvdgohml_parallel.json.gz
    pair smc2gohl_smvcgohml_parallel $E/table_smc2gohl_parallel.json.gz $D/table_smvcgohml_parallel.json.gz
    failures $L/table_smtdgohml_parallel.json.gz $D/table_smvdgohml_parallel.json.gz \
      $L/table_smtcgohml_parallel.json.gz $D/table_smvcgohml_parallel.json.gz ;;
  stage_lot)
    pair smtdgohml_smvdgohml_perpendicular $L/table_smtdgohml_perpendicular.json.gz $D/table_smvdgohml_perpendicular.json.gz
    pair smtcgohml_smvcgohml_perpendicular $L/table_smtcgohml_perpendicular.json.gz $D/table_smvcgohml_perpendicular.json.gz
    pair smd2gohml_smvdgohml_perpendicular $E/table_smd2gohml_perpendicular.json.gz $D/table_smvdgohml_perpendicular.json.gz
    pair smc2gohml_smvcgohml_perpendicular $S/table_smc2gohml_perpendicular.json.gz $D/table_smvcgohml_perpendicular.json.gz ;;
esac
