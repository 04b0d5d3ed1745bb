#!/usr/bin/env bash
# Session 53's paired readings (prereg addendum 72). From the repo root, venv active:
#   bash docs/results/expert_limit_2026-12-24/analyse.sh
set -euo pipefail
D=docs/results/expert_limit_2026-12-24
GL=docs/results/guard_lookahead_2026-12-23
source docs/results/pair.sh
# Primary: the network trained on the limited street labels against the control, both under the stack (street).
pair smd2gohl_smsgohl_parallel "$D/table_smd2gohl_parallel.json.gz" "$D/table_smsgohl_parallel.json.gz"
# Descriptive: the control against session 48's smdgohl (ma-d, trained in session 45 on session 24's recordings).
pair smdgohl_smd2gohl_parallel "$GL/table_smdgohl_parallel.json.gz" "$D/table_smd2gohl_parallel.json.gz"
# Secondary: the rule on the network trained on its labels.
if [ -f "$D/table_smsgohlsg_parallel.json.gz" ]; then
  pair smsgohl_smsgohlsg_parallel "$D/table_smsgohl_parallel.json.gz" "$D/table_smsgohlsg_parallel.json.gz"
  pair smd2gohl_smsgohlsg_parallel "$D/table_smd2gohl_parallel.json.gz" "$D/table_smsgohlsg_parallel.json.gz"
fi
# Addendum 73: the limit on the control, against the control and against the treatment with the limit.
if [ -f "$D/table_smd2gohlsg_parallel.json.gz" ]; then
  pair smd2gohl_smd2gohlsg_parallel "$D/table_smd2gohl_parallel.json.gz" "$D/table_smd2gohlsg_parallel.json.gz"
  pair smd2gohlsg_smsgohlsg_parallel "$D/table_smd2gohlsg_parallel.json.gz" "$D/table_smsgohlsg_parallel.json.gz"
fi
# Addendum 74: the seed-1012 pair, and the two pairs pooled.
if [ -f "$D/table_smscgohl_parallel.json.gz" ]; then
  pair smc2gohl_smscgohl_parallel "$D/table_smc2gohl_parallel.json.gz" "$D/table_smscgohl_parallel.json.gz"
  pair smcgohl_smc2gohl_parallel "$GL/table_smcgohl_parallel.json.gz" "$D/table_smc2gohl_parallel.json.gz"
fi
if [ -f "$D/table_smscgohlsg_parallel.json.gz" ]; then
  pair smscgohl_smscgohlsg_parallel "$D/table_smscgohl_parallel.json.gz" "$D/table_smscgohlsg_parallel.json.gz"
  pair smc2gohl_smc2gohlsg_parallel "$D/table_smc2gohl_parallel.json.gz" "$D/table_smc2gohlsg_parallel.json.gz"
  pair smc2gohlsg_smscgohlsg_parallel "$D/table_smc2gohlsg_parallel.json.gz" "$D/table_smscgohlsg_parallel.json.gz"
fi
pooled() {  # pooled LABEL PAIRED_NAME...: won / lost summed over paired JSONs, exact sign test (two-sided)
  python - "$D" "$@" <<'PY'
import json, math, sys
d, label, names = sys.argv[1], sys.argv[2], sys.argv[3:]
w = l = 0
for n in names:
    p = json.load(open(f"{d}/paired_{n}.json"))
    w, l = w + p["b_parks_a_not"], l + p["a_parks_b_not"]
n, k = w + l, min(w, l)
p2 = min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2**n)
print(f"{label:32s} pooled won {w} lost {l} sign p (two-sided) {p2:.2g}")
PY
}
if [ -f "$D/paired_smc2gohl_smscgohl_parallel.json" ]; then
  pooled "labels, both pairs" smd2gohl_smsgohl_parallel smc2gohl_smscgohl_parallel
fi
if [ -f "$D/paired_smc2gohl_smc2gohlsg_parallel.json" ]; then
  pooled "rule on labels, both pairs" smsgohl_smsgohlsg_parallel smscgohl_smscgohlsg_parallel
  [ -f "$D/paired_smd2gohl_smd2gohlsg_parallel.json" ] && \
    pooled "rule on control, both pairs" smd2gohl_smd2gohlsg_parallel smc2gohl_smc2gohlsg_parallel
  pooled "labels under the rule, both pairs" smd2gohlsg_smsgohlsg_parallel smc2gohlsg_smscgohlsg_parallel
fi
for row in smsgohml smd2gohml; do
  [ -f "$D/table_${row}_perpendicular.json.gz" ] && pair "smdgohml_${row}_perpendicular" \
    "$GL/table_smdgohml_perpendicular.json.gz" "$D/table_${row}_perpendicular.json.gz"
done
if [ -f "$D/table_smsgohml_perpendicular.json.gz" ] && [ -f "$D/table_smd2gohml_perpendicular.json.gz" ]; then
  pair smd2gohml_smsgohml_perpendicular "$D/table_smd2gohml_perpendicular.json.gz" \
    "$D/table_smsgohml_perpendicular.json.gz"
fi
# Where each street row's failures are.
failures "$GL/table_smdgohl_parallel.json.gz" "$D"/table_*_parallel.json.gz
