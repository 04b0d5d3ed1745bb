#!/usr/bin/env bash
# Session 57 (prereg addendum 85): a 1,000-step stage on session 55's 3,000-step networks (mt-d, mt-c) from their
# weights on addendum 84's data (the default's four sets plus the expert's close lane-end starts), peak lr 5e-5
# (warm-up 200, cosine to zero), data-order seeds 3013 / 3012 (mv-d, mv-c), side by side; then each under the
# shipped stack's fields (smvdgohml, smvcgohml), street, then lot. Needs /tmp/pf_mt-d, /tmp/pf_mt-c
# (docs/results/long_finetune_2026-12-24/train.sh) and parking_s57_lane_close_data_bev (run.sh).
source docs/results/hold_box_2026-12-24/common.sh
D=parking_s57_lane_close_data_bev; W=checkpoints/last/pretrained_model
finetune mv-d /tmp/pf_mt-d/$W 5e-5 $D 1000 3013 & finetune mv-c /tmp/pf_mt-c/$W 5e-5 $D 1000 3012 & wait
stack_rows mv
date -u +"done %T"
