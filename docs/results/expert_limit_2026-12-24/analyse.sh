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
