#!/usr/bin/env bash
# Session 60: addendum 91 (m6-d / m6-e: the shipped network fine-tuned on a steer-only lane-end DAgger round) against
# the shipped stack's rows smd2gohl / smd2gohml (primary), the 3,000-step rows and session 57's stage (descriptive):
# `analyse.sh copy`, `analyse.sh street`, `analyse.sh lot`; addendum 92's rows: `analyse.sh ensemble`. Output in analyse.out.
cd /work/main && source .venv/bin/activate
D=docs/results/round_steer_2026-12-25; E=docs/results/expert_limit_2026-12-24; V=docs/results/lane_close_2026-12-24
T=docs/results/long_finetune_2026-12-24
source docs/results/pair.sh
case "$1" in
  copy) copy_rows "sm6dgohml sm6egohml" "m6-d m6-e" ;;
  street)
    against $E smd2gohl sm6dgohml parallel; against $E smd2gohl sm6egohml parallel
    pooled smd2gohl_sm6dgohml_parallel smd2gohl_sm6egohml_parallel
    against $T smtdgohml sm6dgohml parallel; against $T smtcgohml sm6egohml parallel
    pooled smtdgohml_sm6dgohml_parallel smtcgohml_sm6egohml_parallel
    against $V smvdgohml sm6dgohml parallel; against $V smvcgohml sm6egohml parallel
    pooled smvdgohml_sm6dgohml_parallel smvcgohml_sm6egohml_parallel
    failures $E/table_smd2gohl_parallel.json.gz $D/table_sm6dgohml_parallel.json.gz $D/table_sm6egohml_parallel.json.gz
    starts5 $E/table_smd2gohl_parallel.json.gz $D/table_sm6dgohml_parallel.json.gz $D/table_sm6egohml_parallel.json.gz ;;
  lot)
    against $E smd2gohml sm6dgohml perpendicular; against $E smd2gohml sm6egohml perpendicular
    pooled smd2gohml_sm6dgohml_perpendicular smd2gohml_sm6egohml_perpendicular ;;
  ensemble)  # addendum 92 (session 61): the shipped stack with m6-d / m6-e as a second member, street
    copy_rows "e6dgohl e6egohl" ""
    against $E smd2gohl e6dgohl parallel; against $E smd2gohl e6egohl parallel
    against $D sm6dgohml e6dgohl parallel; against $D sm6egohml e6egohl parallel
    failures $D/table_e6dgohl_parallel.json.gz $D/table_e6egohl_parallel.json.gz
    starts5 $D/table_e6dgohl_parallel.json.gz $D/table_e6egohl_parallel.json.gz ;;
esac
