#!/usr/bin/env bash
# Session 34: arm bh (prereg addendum 18). Usage: run_bh.sh "a 1010" "b 1011"
# Trains the given seeds two at a time, then runs both scenarios' full protocol for each (lot first).
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
train() {
  n=$1; seed=$2; t=$(date +%s)
  rm -rf /tmp/pf_bh$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 --policy.hold_loss_weight=0.5 --policy.steer_change_loss_weight=3.0 --policy.brake_onset_loss_weight=3.0 --dataset.repo_id=lerobot_parkformer/parking_s26_default_data_bev --steps=1000 --save_freq=1000 --output_dir=/tmp/pf_bh$n --seed=$seed > /tmp/train_bh$n.log 2>&1
  echo "train bh$n rc=$? $(( $(date +%s) - t )) s $(date)"
}
job() {
  name=$1; sc=$2; t=$(date +%s)
  parking-benchmark --policy $name=/tmp/pf_$name/checkpoints/last/pretrained_model --train-dir $name=/tmp/pf_$name --scenarios $sc --videos 1 --batch-size 16 --workers 1 --output-dir /tmp/bench_${name}_$sc --fresh > /tmp/bench_${name}_$sc.log 2>&1
  echo "$name $sc rc=$? $(( $(date +%s) - t )) s $(date)"
}
export -f train job
printf '%s\n' "$@" | xargs -P 2 -L 1 bash -c 'train $0 $1'
for sc in perpendicular parallel; do
  for pair in "$@"; do echo "bh${pair%% *} $sc"; done
done | xargs -P 2 -L 1 bash -c 'job $0 $1'
echo "ALL DONE $(date)"
