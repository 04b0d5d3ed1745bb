"""Does ACT see the same inputs in the benchmark as in training? Episode 0 of the camera set, frame 0, both ways."""

import torch
from lerobot.datasets.lerobot_dataset import LeRobotDataset
from lerobot.envs import preprocess_observation

from lerobot_parkformer.benchmark.runner import _stack_obs, load_policy
from parking_dataset.episode import make_env
from parking_dataset.settings import RecordSettings

CK = "/tmp/act_cpu/checkpoints/last/pretrained_model"
lp = load_policy(CK, "perpendicular")
ds = LeRobotDataset("lerobot_parkformer/parking_expert_cam", video_backend="pyav")
item = ds[0]
settings = RecordSettings(bev=True, action_noise=0.1)
env = make_env("perpendicular", settings)
obs, _ = env.reset(seed=0)
o = preprocess_observation(_stack_obs([obs]))
o["task"] = [env.task_description]
o = lp.env_preprocessor(o)
o_env = lp.preprocessor(o)
d = {
    k: (v[None] if isinstance(v, torch.Tensor) else v) for k, v in item.items() if k.startswith("observation")
}
d["task"] = [item["task"]]
o_ds = lp.preprocessor(d)
for k in sorted(o_env):
    if not isinstance(o_env[k], torch.Tensor) or k not in o_ds:
        continue
    a, b = o_env[k].float(), o_ds[k].float()
    if a.shape != b.shape:
        print(k, "shape", tuple(a.shape), tuple(b.shape))
        continue
    print(f"{k:40s} env mean {a.mean():+.4f} ds mean {b.mean():+.4f} mean|diff| {(a - b).abs().mean():.4f}")
lp.policy.reset()
with torch.inference_mode():
    a_env = lp.postprocessor(lp.policy.select_action(o_env))
    lp.policy.reset()
    a_ds = lp.postprocessor(lp.policy.select_action(o_ds))
print(
    "action env",
    a_env.numpy().round(3),
    "ds",
    a_ds.numpy().round(3),
    "label",
    item["action"].numpy().round(3),
)
