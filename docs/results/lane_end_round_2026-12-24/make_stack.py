"""Copy a trained pretrained_model folder and set the stack's fields (smdgohml's) in its config.json.

python docs/results/lane_end_round_2026-12-24/make_stack.py SRC_PRETRAINED_MODEL DST
"""

import json
import shutil
import sys

STACK_FIELDS = {
    "decoding": "steer_mean",
    "mirror_ensemble": True,
    "obstacle_brake": True,
    "park_hold": True,
    "pedestrian_guard": "arc_resume",
    "pedestrian_guard_lookahead_m": 2.0,
    "pedestrian_guard_unstall_steps": 10,
}


def make_stack(src: str, dst: str) -> dict:
    """Copy ``src`` to ``dst`` (replacing it) and write the stack's fields into its config.json."""
    shutil.rmtree(dst, ignore_errors=True)
    shutil.copytree(src, dst)
    with open(f"{dst}/config.json") as f:
        config = json.load(f)
    config.update(STACK_FIELDS)
    with open(f"{dst}/config.json", "w") as f:
        json.dump(config, f, indent=4)
    return config


if __name__ == "__main__":
    config = make_stack(sys.argv[1], sys.argv[2])
    print(sys.argv[2], {k: config[k] for k in (*STACK_FIELDS, "mirror_ensemble_scenarios")})
