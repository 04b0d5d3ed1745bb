#!/usr/bin/env bash
# Session 54: the paired readings of addendum 76 and 77 (pedal_mean_moving, pedal_mean_throttle_only) against session 53's rows; output in analyse.out.
cd /work/main && source .venv/bin/activate
D=docs/results/pedal_mean_2026-12-24; E=docs/results/expert_limit_2026-12-24
source docs/results/pair.sh
pair smc2gohl_smc2gohlpm_parallel $E/table_smc2gohl_parallel.json.gz $D/table_smc2gohlpm_parallel.json.gz
pair smd2gohl_smd2gohlpm_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smd2gohlpm_parallel.json.gz
pair smc2gohl_smc2gohlpt_parallel $E/table_smc2gohl_parallel.json.gz $D/table_smc2gohlpt_parallel.json.gz
pair smd2gohl_smd2gohlpt_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smd2gohlpt_parallel.json.gz
failures $E/table_smc2gohl_parallel.json.gz $D/table_smc2gohlpm_parallel.json.gz $D/table_smc2gohlpt_parallel.json.gz \
    $E/table_smd2gohl_parallel.json.gz $D/table_smd2gohlpm_parallel.json.gz $D/table_smd2gohlpt_parallel.json.gz
