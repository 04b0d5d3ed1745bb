#!/usr/bin/env bash
# Session 54 (addendum 78): mn-d / mn-c under the stack against mad2 / mac2 under it (session 53's tables), both
# scenarios; output in analyse.out.
cd /work/main && source .venv/bin/activate
D=docs/results/ego_noise_stack_2026-12-24; E=docs/results/expert_limit_2026-12-24; S=docs/results/shipped_stack_2026-12-24
source docs/results/pair.sh
pair smd2gohl_smndgohml_parallel $E/table_smd2gohl_parallel.json.gz $D/table_smndgohml_parallel.json.gz
pair smc2gohl_smncgohml_parallel $E/table_smc2gohl_parallel.json.gz $D/table_smncgohml_parallel.json.gz
pair smd2gohml_smndgohml_perpendicular $E/table_smd2gohml_perpendicular.json.gz $D/table_smndgohml_perpendicular.json.gz
pair smc2gohml_smncgohml_perpendicular $S/table_smc2gohml_perpendicular.json.gz $D/table_smncgohml_perpendicular.json.gz
failures $E/table_smd2gohl_parallel.json.gz $D/table_smndgohml_parallel.json.gz \
    $E/table_smc2gohl_parallel.json.gz $D/table_smncgohml_parallel.json.gz
