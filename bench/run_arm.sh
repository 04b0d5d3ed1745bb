#!/usr/bin/env bash
# One arm of the pedestrian round: the control's fine-tune (session 30) with extra options, on a given training set,
# for the given seeds two at a time, then both scenarios' full protocol for each (lot first).
# Usage: [HOLD=w] [TRAIN=0] bench/run_arm.sh ARM DATASET "EXTRA OPTIONS" "a 1010" "b 1011" ...   (HOLD: hold_loss_weight, 1.0)
# Arm yd (prereg addendum 19):
#   bench/run_arm.sh yd lerobot_parkformer/parking_s35_yo_round_data_bev \
#     "--policy.brake_onset_loss_weight=3.0 --policy.brake_onset_near_pedestrian=true" "a 1010" "b 1011"
# Sessions 32-34's bo, yo and bh are the same on parking_s26_default_data_bev (their run_bo2.sh, run_yo.sh, run_bh.sh).
# Outputs: /tmp/pf_<ARM><n> (checkpoint), /tmp/train_<ARM><n>.log, /tmp/bench_<ARM><n>_<scenario>/ (table, videos).
cd "$(dirname "$0")/.."
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
export ARM=$1 DATASET=$2 EXTRA=$3
shift 3
train() {
  n=$1; seed=$2; t=$(date +%s)
  rm -rf /tmp/pf_$ARM$n
  # shellcheck disable=SC2086  # EXTRA is a list of options
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=${HOLD:-1.0} --policy.steer_change_loss_weight=3.0 $EXTRA \
    --dataset.repo_id=$DATASET --steps=1000 --save_freq=1000 --output_dir=/tmp/pf_$ARM$n --seed=$seed \
    > /tmp/train_$ARM$n.log 2>&1
  echo "train $ARM$n rc=$? $(( $(date +%s) - t )) s $(date)"
}
job() {
  name=$1; sc=$2; t=$(date +%s)
  parking-benchmark --policy $name=/tmp/pf_$name/checkpoints/last/pretrained_model --train-dir $name=/tmp/pf_$name \
    --scenarios $sc --videos 1 --batch-size 16 --workers 1 --output-dir /tmp/bench_${name}_$sc --fresh \
    > /tmp/bench_${name}_$sc.log 2>&1
  echo "$name $sc rc=$? $(( $(date +%s) - t )) s $(date)"
}
export -f train job
# TRAIN=0: benchmark the arm's existing checkpoints only (an inference-time arm on copies of trained ones).
if [ "${TRAIN:-1}" != 0 ]; then printf '%s\n' "$@" | xargs -P 2 -L 1 bash -c 'train $0 $1'; fi
for sc in perpendicular parallel; do
  for pair in "$@"; do echo "$ARM${pair%% *} $sc"; done
done | xargs -P 2 -L 1 bash -c 'job $0 $1'
echo "ALL DONE $(date)"
