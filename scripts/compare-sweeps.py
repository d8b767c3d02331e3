#!/usr/bin/env python3
"""The muscle forces of two sweeps of one model side by side: the largest difference.

    scripts/compare-sweeps.py A.json B.json

A and B are `elbow-effort sweep --json` outputs of the same angles and load cases (for
example the direct and the iterative solver at one mesh size). For every pose the difference
of each muscle's force is taken relative to that pose's largest force in A (a slack muscle's
zero is compared in newtons that way, not relative to itself); the largest such ratio is
printed, with where it is, and the number of rows whose slack flags differ. Exits 1 when the
rows do not match (other angles, cases or muscles).
"""
import json
import sys
from collections import defaultdict


def main(path_a, path_b):
    a, b = (json.load(open(p)) for p in (path_a, path_b))
    largest = defaultdict(float)
    for row in a["rows"]:
        pose = (row["angle_deg"], row["load_case"])
        largest[pose] = max(largest[pose], abs(row["force_n"]))
    worst, where, slack = 0.0, None, 0
    if len(a["rows"]) != len(b["rows"]):
        sys.exit(f"{len(a['rows'])} rows against {len(b['rows'])}")
    for ra, rb in zip(a["rows"], b["rows"]):
        key = (ra["angle_deg"], ra["load_case"], ra["muscle"])
        if key != (rb["angle_deg"], rb["load_case"], rb["muscle"]):
            sys.exit(f"rows differ: {key}")
        rel = abs(ra["force_n"] - rb["force_n"]) / largest[key[:2]]
        if rel > worst:
            worst, where = rel, (*key, ra["force_n"], rb["force_n"])
        slack += ra["slack"] != rb["slack"]
    print(f"rows {len(a['rows'])}; largest |ΔF| / the pose's largest force = {worst:.2e}"
          f" at {where}; slack flags differing: {slack}")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
