#!/usr/bin/env bash
# Session 36, addendum 22: lane 1 benchmarks the pilot ydg-a (session 35's ydg) on both scenarios; lane 2 trains
# ydg-b (yd-b + 300 steps, go weight 3, seed 1011) and ydg5 (yd-a + 300 steps, go weight 5, seed 1010), each
# followed by the frames probe on yd's round. One torch thread a lane.
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
D=docs/results/go_weight_pilot_2026-12-21
[ -e /tmp/pf_ydga ] || cp -r /tmp/pf_ydg /tmp/pf_ydga
cp /tmp/train_ydg.log /tmp/train_ydga.log
bench() {
  name=$1; sc=$2; t=$(date +%s)
  parking-benchmark --policy $name=/tmp/pf_$name/checkpoints/last/pretrained_model --train-dir $name=/tmp/pf_$name \
    --scenarios $sc --videos 1 --batch-size 16 --workers 1 --output-dir /tmp/bench_${name}_$sc --fresh \
    > /tmp/bench_${name}_$sc.log 2>&1
  echo "$name $sc rc=$? $(( $(date +%s) - t )) s $(date)"
}
more() {
  name=$1; from=$2; seed=$3; go=$4; t=$(date +%s)
  rm -rf /tmp/pf_$name
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=/tmp/pf_$from/checkpoints/last/pretrained_model --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.brake_onset_loss_weight=3.0 \
    --policy.brake_onset_near_pedestrian=true --policy.go_loss_weight=$go \
    --dataset.repo_id=lerobot_parkformer/parking_s35_yo_round_data_bev \
    --steps=300 --save_freq=300 --output_dir=/tmp/pf_$name --seed=$seed > /tmp/train_$name.log 2>&1
  echo "train $name rc=$? $(( $(date +%s) - t )) s $(date)"
  python bench/yield_probe.py frames /tmp/pf_$name/checkpoints/last/pretrained_model \
    --repo-id lerobot_parkformer/parking_s35_dagger_yo_ahead_bev --threads 1 \
    --output $D/frames_$name.json > /tmp/frames_$name.log 2>&1
  echo "frames $name rc=$? $(date)"
}
(bench ydga perpendicular; bench ydga parallel) &
(more ydgb ydb 1011 3.0; more ydg5 yda 1010 5.0) &
wait
echo "ALL DONE $(date)"
