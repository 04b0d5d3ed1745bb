cd /work/main
export HF_HUB_OFFLINE=1 HF_LEROBOT_HOME=/tmp/lerobot_home OMP_NUM_THREADS=1
source .venv/bin/activate
train() {
  n=$1; seed=$2; t=$(date +%s)
  rm -rf /tmp/pf_ma$n
  lerobot-train --config_path=configs/parkformer_bev_dagger_cpu.json \
    --policy.path=lerobot_parkformer/pretrained/parkformer_bev_opening_cpu --policy.optimizer_lr=1e-4 \
    --policy.hold_loss_weight=1.0 --policy.steer_change_loss_weight=3.0 --policy.mirror_augment_prob=0.5 \
    --dataset.repo_id=lerobot_parkformer/parking_s26_default_data_bev --steps=1000 --save_freq=1000 --output_dir=/tmp/pf_ma$n --seed=$seed \
    > /tmp/train_ma$n.log 2>&1
  echo "train ma$n rc=$? $(( $(date +%s) - t )) s $(date)"
}
train c 1012 & train d 1013 & wait
