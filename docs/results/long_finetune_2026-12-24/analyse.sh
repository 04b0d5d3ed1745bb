#!/usr/bin/env bash
# Session 55 (addendum 79): mt-d / mt-c under the stack against mad2 / mac2 under it (sessions 53-54's tables);
# `analyse.sh street` or `analyse.sh lot` (default both); output in analyse.out.
cd /work/main && source .venv/bin/activate
D=docs/results/long_finetune_2026-12-24; E=docs/results/expert_limit_2026-12-24; S=docs/results/shipped_stack_2026-12-24
source docs/results/pair.sh
if [ "${1:-both}" != lot ]; then
  pair smd2gohl_smtdgohml_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smtdgohml_parallel.json.gz
  pair smc2gohl_smtcgohml_parallel $E/table_smc2gohl_parallel.json.gz $D/table_smtcgohml_parallel.json.gz
  failures $E/table_smd2gohl_parallel.json.gz $D/table_smtdgohml_parallel.json.gz \
      $E/table_smc2gohl_parallel.json.gz $D/table_smtcgohml_parallel.json.gz
fi
if [ "${1:-both}" != street ]; then
  pair smd2gohml_smtdgohml_perpendicular $E/table_smd2gohml_perpendicular.json.gz $D/table_smtdgohml_perpendicular.json.gz
  pair smc2gohml_smtcgohml_perpendicular $S/table_smc2gohml_perpendicular.json.gz $D/table_smtcgohml_perpendicular.json.gz
  failures $E/table_smd2gohml_perpendicular.json.gz $D/table_smtdgohml_perpendicular.json.gz \
      $S/table_smc2gohml_perpendicular.json.gz $D/table_smtcgohml_perpendicular.json.gz
fi
# addendum 80: mt-e (seed 1014) against the shipped stack's street row
if [ "${1:-both}" != lot ] && [ -f $D/table_smtegohml_parallel.json.gz ]; then
  pair smd2gohl_smtegohml_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smtegohml_parallel.json.gz
  failures $E/table_smd2gohl_parallel.json.gz $D/table_smtegohml_parallel.json.gz
fi
