#!/usr/bin/env bash
# Session 35, addendum 21: two 300-step continuations of yd-a (same options; and with the go weight 3), side by
# side, then the frames probe of each on yd's round.
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
more() {
  name=$1; shift; t=$(date +%s)
  rm -rf /tmp/pf_$name
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=/tmp/pf_yda/checkpoints/last/pretrained_model --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.brake_onset_loss_weight=3.0 \
    --policy.brake_onset_near_pedestrian=true "$@" --dataset.repo_id=lerobot_parkformer/parking_s35_yo_round_data_bev \
    --steps=300 --save_freq=300 --output_dir=/tmp/pf_$name --seed=1010 > /tmp/train_$name.log 2>&1
  echo "train $name rc=$? $(( $(date +%s) - t )) s $(date)"
  python bench/yield_probe.py frames /tmp/pf_$name/checkpoints/last/pretrained_model \
    --repo-id lerobot_parkformer/parking_s35_dagger_yo_ahead_bev --threads 1 \
    --output docs/results/dagger_yo_round_2026-12-21/frames_$name.json > /tmp/frames_$name.log 2>&1
  echo "frames $name rc=$? $(date)"
}
more ydm &
more ydg --policy.go_loss_weight=3.0 &
wait
echo "ALL DONE $(date)"
