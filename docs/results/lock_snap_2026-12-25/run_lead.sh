#!/usr/bin/env bash
# Session 58 (prereg addendum 88): `steer_lead_steps` 1 and 2 on the shipped stack (smd2gohml) and its second seed
# (smc2gohml): rows smd2gohmlsl1, smc2gohmlsl1, then smd2gohmlsl2, smc2gohmlsl2, street, two side by side, full
# protocol. Needs /tmp/pf_smd2gohml and /tmp/pf_smc2gohml (docs/results/shipped_stack_2026-12-24).
source docs/results/hold_box_2026-12-24/common.sh
for k in 1 2; do
  for r in smd2gohml smc2gohml; do copy_with ${r}sl$k $r "{\"steer_lead_steps\": $k}"; done
  bench smd2gohmlsl$k parallel & bench smc2gohmlsl$k parallel & wait
done
date -u +"done %T"
