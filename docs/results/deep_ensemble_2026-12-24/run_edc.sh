#!/usr/bin/env bash
# Session 51 (prereg addendum 63): row edc = smdgohml (session 48) + ensemble_paths [ma-c's smcgohl], full protocol,
# street and lot at once (one core each).
source docs/results/hold_box_2026-12-24/common.sh
rm -rf /tmp/pf_edc && cp -r /tmp/pf_smdgohml /tmp/pf_edc
python - /tmp/pf_edc/config.json <<'PY'
import json, sys
cfg = json.load(open(sys.argv[1]))
assert cfg["mirror_ensemble"] and not cfg.get("ensemble_paths")
cfg["ensemble_paths"] = ["/tmp/pf_smcgohl"]
json.dump(cfg, open(sys.argv[1], "w"), indent=4)
PY
bench edc parallel & bench edc perpendicular & wait
