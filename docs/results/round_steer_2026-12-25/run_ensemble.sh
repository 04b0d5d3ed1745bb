#!/usr/bin/env bash
# Session 61 (prereg addendum 92, exploratory): the shipped stack (parkformer_bev_stack_cpu) with one of addendum 91's
# fine-tunes as a second ensemble member (ensemble_paths; docs/policy.md, "A deep ensemble of networks"): e6dgohl =
# stack + m6-d, e6egohl = stack + m6-e, street only, side by side, full protocol. Needs /tmp/pf_m6d and /tmp/pf_m6e
# (this folder's run.sh train).
source docs/results/hold_box_2026-12-24/common.sh
rm -rf /tmp/pf_stack && cp -r lerobot_parkformer/pretrained/parkformer_bev_stack_cpu /tmp/pf_stack
for s in d e; do copy_with e6${s}gohl stack "{\"ensemble_paths\": [\"/tmp/pf_m6$s\"]}"; done
bench e6dgohl parallel & bench e6egohl parallel & wait
date -u +"done %T"
