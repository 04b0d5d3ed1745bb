#!/usr/bin/env bash
# Session 54 (prereg addendum 75): smc2gohml (mac2 under the stack + the lot-only mirror ensemble; lot) and e2 (mad2 +
# mac2 as a deep ensemble under the stack; street), full protocol, side by side. Needs session 53's rows
# (docs/results/expert_limit_2026-12-24/run_rows.sh pair2 and street: /tmp/pf_smc2gohl, /tmp/pf_smd2gohl, /tmp/pf_mc2).
source docs/results/hold_box_2026-12-24/common.sh
copy_with smc2gohml smc2gohl '{"mirror_ensemble": true}'
copy_with e2 smd2gohl '{"ensemble_paths": ["/tmp/pf_mc2"]}'
bench smc2gohml perpendicular & bench e2 parallel & wait
