"""Copy a trained pretrained_model folder and set the stack's fields (smdgohml's) in its config.json."""
import json, shutil, sys
src, dst = sys.argv[1], sys.argv[2]
shutil.rmtree(dst, ignore_errors=True)
shutil.copytree(src, dst)
c = json.load(open(f"{dst}/config.json"))
c.update(decoding="steer_mean", mirror_ensemble=True, obstacle_brake=True, park_hold=True,
         pedestrian_guard="arc_resume", pedestrian_guard_lookahead_m=2.0, pedestrian_guard_unstall_steps=10)
json.dump(c, open(f"{dst}/config.json", "w"), indent=4)
print(dst, {k: c[k] for k in ("decoding", "mirror_ensemble", "mirror_ensemble_scenarios", "obstacle_brake",
                              "park_hold", "pedestrian_guard", "pedestrian_guard_lookahead_m")})
