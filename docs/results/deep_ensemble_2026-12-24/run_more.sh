#!/usr/bin/env bash
# Session 51 (prereg addenda 64 and 66): rows e4 and edr (edc's config with more members) and eab (ma-a's stack with
# ma-b as its member), street only. Run as
#   bash docs/results/deep_ensemble_2026-12-24/run_more.sh e4    # or edr, eab
source docs/results/hold_box_2026-12-24/common.sh
case $1 in
  e4) members='["/tmp/pf_smagohl", "/tmp/pf_smbgohl", "/tmp/pf_smcgohl"]' ;;
  edr) members='["/tmp/pf_smcgohl", "/tmp/pf_mrds", "/tmp/pf_mrcs"]' ;;
  eab) members='["/tmp/pf_smbgohl"]' ;;
  *) echo "usage: $0 e4|edr|eab" >&2; exit 2 ;;
esac
base=smdgohml
[ "$1" = eab ] && base=smagohml
copy_with $1 $base "{\"ensemble_paths\": $members}"
bench $1 parallel
