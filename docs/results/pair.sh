# Sourced by the session folders' analyse.sh (sessions 45-48): pair NAME A B writes $D/paired_NAME.json (run-for-run
# outcomes, sign test) and $D/heading_NAME.json (heading errors, Wilcoxon) for two benchmark tables, and prints one line.
pair() {
    python docs/results/pedestrian_guard_2026-12-22/paired.py "$2" "$3" --json "$D/paired_$1.json" > /dev/null
    python docs/results/mirror_ensemble_2026-12-23/heading.py "$2" "$3" --json "$D/heading_$1.json" > /dev/null
    python - "$D/paired_$1.json" "$D/heading_$1.json" "$1" <<'PY'
import json, sys
p, h = (json.load(open(f)) for f in sys.argv[1:3])
b, w = h["b"], h["paired_on_both_parked"]
print(f"{sys.argv[3]:32s} won {p['b_parks_a_not']:3d} lost {p['a_parks_b_not']:3d} sign p {p['sign_test_p']:.2g} | "
      f"OE {h['a']['OE']:.3f} -> {b['OE']:.3f} signed {h['a']['signed_mean']:+.3f} -> {b['signed_mean']:+.3f} "
      f"| |err| Wilcoxon p {w['abs_heading_error_b_minus_a']['p']:.1g} (n {w['n']})")
PY
}
# same_runs LABEL A B prints how many runs of two benchmark tables (json or json.gz, one scenario, one row each) differ
# in outcome, final pose or time: 0 where the change between them cannot reach that scenario (session 47-48's check
# that the lot-only mirror ensemble leaves the street alone).
same_runs() {
    python - "$2" "$3" "$1" <<'PY'
import gzip, json, sys
def runs(path):
    table = json.load(gzip.open(path) if path.endswith(".gz") else open(path))
    return {r["seed"]: r for r in next(iter(next(iter(table["scenarios"].values()))["rows"].values()))["runs"]}
a, b = runs(sys.argv[1]), runs(sys.argv[2])
keys = ("termination", "final_pose", "elapsed_time")
print(f"{sys.argv[3]}: runs differing", sum(any(a[s][k] != b[s][k] for k in keys) for s in a), "of", len(a))
PY
}
# failures A [B ...] prints, for each street benchmark table (json or json.gz, one row), where its failed runs are:
# (slot, termination, what it hit) counts, slot 5's starts 3-5 (the planter's) apart, and how many of slot 5's runs
# parked (sessions 48-49).
failures() {
    python - "$@" <<'PY'
import collections, gzip, json, sys
for f in sys.argv[1:]:
    table = json.load(gzip.open(f) if f.endswith(".gz") else open(f))
    name, row = next(iter(next(iter(table["scenarios"].values()))["rows"].items()))
    runs, where = row["runs"], collections.Counter()
    for r in runs:
        if not r["success"]:
            slot = f"slot {r['target_slot']}" + (" starts 3-5" if r["target_slot"] == 5 and r["start_pose_index"] in (3, 4, 5) else "")
            where[(slot, r["termination"], "+".join(r["collided_with"]))] += 1
    slot5 = [r["success"] for r in runs if r["target_slot"] == 5]
    print(f"{name:10s} slot 5 parked {sum(slot5)} of {len(slot5)}", dict(sorted(where.items())))
PY
}
# against DIR_A A B SCENARIO: pair A_B_SCENARIO on DIR_A/table_A_SCENARIO.json.gz and $D/table_B_SCENARIO.json.gz (the
# session folder's own row B against an earlier row A; sessions 56-57).
against() {
    pair "$2_$3_$4" "$1/table_$2_$4.json.gz" "$D/table_$3_$4.json.gz"
}
# pooled A B: the sign test over the won / lost counts of $D/paired_A.json and $D/paired_B.json (session 59).
pooled() {
  python - "$D/paired_$1.json" "$D/paired_$2.json" <<'PY'
import json, math, sys
w = l = 0
for f in sys.argv[1:]:
    p = json.load(open(f)); w += p["b_parks_a_not"]; l += p["a_parks_b_not"]
n, k = w + l, min(w, l)
p = min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2**n) if n else 1.0
print(f"pooled {sys.argv[1].split('paired_')[1][:-5]} + {sys.argv[2].split('paired_')[1][:-5]}: won {w} lost {l} sign p {p:.2g}")
PY
}
# starts5 TABLE...: for street tables, slot 5 parked from its starts 3-5 (of 24) and 0-5 (of 48), slots 1 and 3
# parked (of 256; session 59).
starts5() {
  python - "$@" <<'PY'
import gzip, json, sys
for f in sys.argv[1:]:
    t = json.load(gzip.open(f) if f.endswith(".gz") else open(f))
    name, row = next(iter(next(iter(t["scenarios"].values()))["rows"].items()))
    r = row["runs"]
    s5 = lambda ks: sum(x["success"] for x in r if x["target_slot"] == 5 and x["start_pose_index"] in ks)
    s13 = sum(x["success"] for x in r if x["target_slot"] in (1, 3))
    print(f"{name:10s} slot 5 starts 3-5 {s5((3, 4, 5))}/24, starts 0-5 {s5(range(6))}/48; slots 1+3 {s13}/256")
PY
}
# copy_rows "ROWS" "RUNS": each row's benchmark table (/tmp/bench_ROW_SCENARIO, both scenarios where measured) into
# $D as table_ROW_SCENARIO.md and .json.gz, and the `step:` lines of each training log /tmp/s57/train_RUN.log into
# $D/train_RUN.log (sessions 59-60).
copy_rows() {
  local r s n
  for r in $1; do for s in parallel perpendicular; do
    [ -f /tmp/bench_${r}_$s/table.json ] || continue
    cp /tmp/bench_${r}_$s/table.md $D/table_${r}_$s.md; gzip -nc /tmp/bench_${r}_$s/table.json > $D/table_${r}_$s.json.gz
  done; done
  for n in $2; do grep -ao "step:.*" /tmp/s57/train_$n.log > $D/train_$n.log; done
}
