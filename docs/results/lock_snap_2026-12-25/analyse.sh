#!/usr/bin/env bash
# Session 58: addendum 86 (`steer_mean_lock_snap` 0.8) on four folders against the same folders without it:
# `analyse.sh street`, `analyse.sh lot`; addendum 87 (mw-d / mw-c: close-ahead open-lane starts added to mv's stage)
# against mv-d / mv-c and the 1,000-step rows: `analyse.sh close_ahead`, `analyse.sh close_ahead_lot`; addendum 88
# (`steer_lead_steps` 1 and 2 on the shipped pair): `analyse.sh lead`. Output in analyse.out.
cd /work/main && source .venv/bin/activate
D=docs/results/lock_snap_2026-12-25; E=docs/results/expert_limit_2026-12-24; S=docs/results/shipped_stack_2026-12-24
V=docs/results/lane_close_2026-12-24
source docs/results/pair.sh
case "$1" in
  street)
    against $E smd2gohl smd2gohmlk parallel; against $E smc2gohl smc2gohmlk parallel
    against $V smvdgohml smvdgohmlk parallel; against $V smvcgohml smvcgohmlk parallel
    against $E smd2gohl smvdgohmlk parallel; against $E smc2gohl smvcgohmlk parallel
    failures $E/table_smd2gohl_parallel.json.gz $D/table_smd2gohmlk_parallel.json.gz \
      $E/table_smc2gohl_parallel.json.gz $D/table_smc2gohmlk_parallel.json.gz \
      $V/table_smvdgohml_parallel.json.gz $D/table_smvdgohmlk_parallel.json.gz \
      $V/table_smvcgohml_parallel.json.gz $D/table_smvcgohmlk_parallel.json.gz ;;
  lot)
    # only the shipped pair's lot was run (addendum 86's deviation)
    against $E smd2gohml smd2gohmlk perpendicular; against $S smc2gohml smc2gohmlk perpendicular ;;
  close_ahead)
    against $V smvdgohml smwdgohml parallel; against $V smvcgohml smwcgohml parallel
    against $E smd2gohl smwdgohml parallel; against $E smc2gohl smwcgohml parallel
    failures $V/table_smvdgohml_parallel.json.gz $D/table_smwdgohml_parallel.json.gz \
      $V/table_smvcgohml_parallel.json.gz $D/table_smwcgohml_parallel.json.gz ;;
  lead)
    for k in 1 2; do
      against $E smd2gohl smd2gohmlsl$k parallel; against $E smc2gohl smc2gohmlsl$k parallel
    done
    failures $D/table_smd2gohmlsl1_parallel.json.gz $D/table_smc2gohmlsl1_parallel.json.gz \
      $D/table_smd2gohmlsl2_parallel.json.gz $D/table_smc2gohmlsl2_parallel.json.gz ;;
  close_ahead_lot)
    against $V smvdgohml smwdgohml perpendicular; against $V smvcgohml smwcgohml perpendicular ;;
esac
