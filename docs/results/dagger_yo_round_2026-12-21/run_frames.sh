#!/usr/bin/env bash
# Session 35: the frames probe (bench/yield_probe.py frames, now with the standing groups) on yd's round, for yo-a
# (yo's recipe without the round) and yd-a (with it), one thread each, side by side.
cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
D=docs/results/dagger_yo_round_2026-12-21
probe() {
  python bench/yield_probe.py frames /tmp/pf_$1/checkpoints/last/pretrained_model \
      --repo-id lerobot_parkformer/parking_s35_dagger_yo_ahead_bev --threads 1 \
      --output docs/results/dagger_yo_round_2026-12-21/frames_$1.json > /tmp/frames_$1.log 2>&1
  echo "frames $1 rc=$? $(date)"
}
export -f probe
printf "%s\n" yoa yda | xargs -P 2 -L 1 bash -c 'probe $0'
echo "ALL DONE $(date)"
