"""ACT's first predicted action against the expert's label on 400 frames of its own training set (open loop)."""

import numpy as np
import torch
from lerobot.datasets.lerobot_dataset import LeRobotDataset

from lerobot_parkformer.benchmark.runner import load_policy

lp = load_policy("/tmp/act_cpu/checkpoints/last/pretrained_model", "perpendicular")
ds = LeRobotDataset("lerobot_parkformer/parking_expert_cam", video_backend="pyav")
rng = np.random.default_rng(0)
idx = rng.choice(len(ds), 400, replace=False)
pred, label = [], []
for i in idx:
    item = ds[int(i)]
    d = {
        k: (v[None] if isinstance(v, torch.Tensor) else v)
        for k, v in item.items()
        if k.startswith("observation")
    }
    d["task"] = [item["task"]]
    lp.policy.reset()
    with torch.inference_mode():
        a = lp.postprocessor(lp.policy.select_action(lp.preprocessor(d)))
    pred.append(a.numpy()[0])
    label.append(item["action"].numpy())
pred, label = np.array(pred), np.array(label)
rev = label[:, 2] > 0.5
print("frames", len(idx), "label reverse share", rev.mean().round(3))
print(
    "pred reverse > 0.5 share",
    (pred[:, 2] > 0.5).mean().round(3),
    "pred reverse mean on reverse frames",
    pred[rev, 2].mean().round(3),
    "on forward frames",
    pred[~rev, 2].mean().round(3),
)
print("gear agreement", ((pred[:, 2] > 0.5) == rev).mean().round(3))
print("mean |err| pedal / steer", np.abs(pred[:, :2] - label[:, :2]).mean(0).round(3))
