"""Longest standing spell of each traced street failure of smdgoh, and which test-time rules changed the control in it.

Traces first (one per failed run index of smdgoh's street table; session 47 traced the 11 lowest of its 27):

    python bench/trace_run.py /tmp/pf_smdgoh --scenario parallel --run N --every 1 --rules > traces/run_N.txt

then ``python docs/results/park_hold_2026-12-23/census.py traces/`` prints one line per trace: termination, the
longest spell of |v| < 0.05 m/s (the policy's standstill) with its start, the rules that changed the printed control
on its steps (``net``: none) and the rule steps over the whole run.
"""

from __future__ import annotations

import collections
import re
import sys
from pathlib import Path


def summarise(path: Path) -> str:
    lines = path.read_text().splitlines()
    head = next(line for line in lines if line.startswith("run "))
    end = next(line for line in lines if line.startswith("end:"))
    steps = [line for line in lines if line.startswith("t ")]
    spells: list[tuple[int, int, dict[str, int]]] = []
    length, start, rules = 0, 0, collections.Counter()
    for i, line in enumerate(steps + ["t end v +9.99"]):
        speed = float(re.search(r"v ([+-]\d+\.\d+)", line).group(1))
        rule = line.split("<- ")[1] if "<- " in line else "net"
        if abs(speed) < 0.05:
            if length == 0:
                start, rules = i, collections.Counter()
            length += 1
            rules[rule] += 1
        elif length:
            spells.append((length, start, dict(rules)))
            length = 0
    longest = max(spells, default=(0, 0, {}))
    overall = collections.Counter(line.split("<- ")[1] for line in steps if "<- " in line)
    return (
        f"{head.split(':')[0]}: {end[5:].split(' after')[0].strip()} | longest stand {longest[0] / 10:.1f} s from "
        f"{longest[1] / 10:.1f} s {longest[2]} | rule steps {dict(overall)}"
    )


if __name__ == "__main__":
    folder = Path(sys.argv[1])
    for trace in sorted(folder.glob("run_*.txt"), key=lambda p: int(re.findall(r"\d+", p.name)[0])):
        print(summarise(trace))
