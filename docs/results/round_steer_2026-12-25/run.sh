#!/usr/bin/env bash
# Session 60 (prereg addendum 91): addendum 90's design rebuilt on what survives a fresh machine. A lane-end DAgger
# round (240 street episodes, seed 64000) driven by the shipped stack itself (parkformer_bev_stack_cpu), expert share
# 0.3, labelled by the expert that re-plans on the move; appended after the default's four sets (1,800 episodes, so the
# round is episodes 1,800-2,039); the shipped network (mad2) fine-tuned 1,000 steps on it at peak lr 5e-5 with the
# round's frames training the steer only (--policy.steer_only_from_episode=1800), seeds 3013 / 3012 (m6-d, m6-e) side
# by side; each under the shipped stack's fields (sm6dgohml, sm6egohml), street, then lot. Needs the default's four
# sets (docs/results/expert_limit_2026-12-24/record_default.sh). `round`, `train`, `street` and `lot` run apart
# (default: all).
source docs/results/hold_box_2026-12-24/common.sh
mkdir -p /tmp/s60
R=lerobot_parkformer/parking_s60_dagger_lane_end_stack_bev
S=lerobot_parkformer/pretrained/parkformer_bev_stack_cpu
if [ "${1:-all}" = all ] || [ "$1" = round ]; then
  date -u +"round %T"
  parking-dataset record --repo-id $R --episodes 240 --scenarios parallel --bev --no-cameras --seed 64000 \
      --start-distance 2.5,6 --start-side any --lane-end-prob 1.0 --lane-end-side ahead --expert-opening-margin 0.5 \
      --dagger $S --dagger-expert-share 0.3 --dagger-replan-moving --workers 2 --no-progress --overwrite
  date -u +"combine %T"
  parking-dataset combine --repo-id lerobot_parkformer/parking_s60_round_steer_data_bev --overwrite --sources \
      lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
      lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev $R
fi
if [ "${1:-all}" = all ] || [ "$1" = train ]; then
  date -u +"train %T"
  # The network alone: the shipped weights and processors under a config.json whose stack fields are at their
  # defaults, so that the fine-tunes' configs can take the stack's fields again through copy_with.
  rm -rf /tmp/pf_mad2net && cp -r $S /tmp/pf_mad2net
  python - /tmp/pf_mad2net/config.json <<'PY'
import dataclasses, json, sys
from lerobot_parkformer.configuration_parkformer import ParkformerConfig
fields = {f.name: f for f in dataclasses.fields(ParkformerConfig)}
stack = ("decoding", "pedestrian_guard", "pedestrian_guard_unstall_steps", "pedestrian_guard_lookahead_m",
         "obstacle_brake", "park_hold", "mirror_ensemble")
cfg = json.load(open(sys.argv[1]))
for k in stack:
    f = fields[k]
    cfg[k] = f.default_factory() if f.default is dataclasses.MISSING else f.default
json.dump(cfg, open(sys.argv[1], "w"), indent=4)
PY
  D=parking_s60_round_steer_data_bev; W=checkpoints/last/pretrained_model; X=--policy.steer_only_from_episode=1800
  finetune m6-d /tmp/pf_mad2net 5e-5 $D 1000 3013 $X & finetune m6-e /tmp/pf_mad2net 5e-5 $D 1000 3012 $X & wait
  for s in d e; do
    rm -rf /tmp/pf_m6$s && cp -r /tmp/pf_m6-$s/$W /tmp/pf_m6$s
    copy_with sm6${s}gohml m6$s "$STACK_FIELDS"
  done
fi
if [ "${1:-all}" = all ] || [ "$1" = street ]; then
  bench sm6dgohml parallel & bench sm6egohml parallel & wait
fi
if [ "${1:-all}" = all ] || [ "$1" = lot ]; then
  bench sm6dgohml perpendicular & bench sm6egohml perpendicular & wait
fi
date -u +"done %T"
