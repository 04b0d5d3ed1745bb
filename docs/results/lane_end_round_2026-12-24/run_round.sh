#!/usr/bin/env bash
# Session 49 (prereg addendum 58): a street DAgger round at the lane end, driven by the stack at ma-d (smdgohl:
# ma-d + steer_mean + arc_resume guard with a 2 m look-ahead + obstacle brake + park hold), labelled by the expert;
# then the ma-c / ma-d recipe (the opening default + 1,000 steps, mirror augmentation 0.5) on the default's data
# plus this round, at ma-c's and ma-d's seeds. Writes /tmp/pf_ml{c,d} and the logs in /tmp/s49.
# With the argument rm (addendum 59): the labeller re-plans on the move (--dagger-replan-moving), the same seeds,
# starts and driver; writes the _rm_ datasets and /tmp/pf_mr{c,d}. (Addendum 59 ran this as run_round_rm.sh, the
# same commands; merged here afterwards.)
set -euo pipefail
cd /work/main
source .venv/bin/activate
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
if [ "${1:-}" = rm ]; then S=_rm; P=mr; RM=--dagger-replan-moving; else S=; P=ml; RM=; fi
date -u +"round %T"
parking-dataset record --repo-id lerobot_parkformer/parking_s49_dagger_lane_end${S}_bev --episodes 240 \
    --scenarios parallel --bev --no-cameras --seed 62000 --start-distance 2.5,6 --start-side any \
    --lane-end-prob 1.0 --lane-end-side ahead --expert-opening-margin 0.5 \
    --dagger /tmp/pf_smdgohl --dagger-expert-share 0.3 $RM --workers 2 --no-progress --overwrite
date -u +"combine %T"
parking-dataset combine --repo-id lerobot_parkformer/parking_s49_lane_end${S}_data_bev --overwrite --sources \
    lerobot_parkformer/parking_sag_expert_lot_bev lerobot_parkformer/parking_sag_expert_par_om05_bev \
    lerobot_parkformer/parking_sag_expert_lane_om05_bev lerobot_parkformer/parking_sag_dagger_ahead2g_bev \
    lerobot_parkformer/parking_s49_dagger_lane_end${S}_bev
date -u +"train %T"
train() {
  n=$1; seed=$2; t=$(date +%s)
  rm -rf /tmp/pf_$P$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/parking_s49_lane_end${S}_data_bev --steps=1000 --save_freq=1000 \
    --output_dir=/tmp/pf_$P$n --seed=$seed > /tmp/s49/train_$P$n.log 2>&1
  echo "train $P$n rc=$? $(( $(date +%s) - t )) s $(date -u +%T)"
}
train c 1012 & train d 1013 & wait
date -u +"done %T"
