#!/usr/bin/env python3
"""Quartile tables of a Monte Carlo's runs.csv (`armsp montecarlo … --out DIR`), as used in
docs/REPRODUCTION.md. Standard library only.

    python3 scripts/mc_quartiles.py DIR/runs.csv            # per TAR × ORPP pair
    python3 scripts/mc_quartiles.py DIR/runs.csv --all      # all rows together
"""
import csv
import sys
from collections import Counter, defaultdict

METRICS = [
    ("residual_time_s", "residual s", 0),
    ("route_time_s", "route time s", 0),
    ("weight", "weight", 1),
    ("tasks_completed", "tasks", 0),
    ("tar_cost", "C_TAR", 4),
    ("cost_total", "Cost_total", 2),
    ("violation", "violation", 3),
    ("cpu_tar_s", "CPU TAR s", 3),
    ("cpu_orpp_s", "CPU ORPP s", 2),
]


def quantile(v, q):
    """Linear interpolation between order statistics."""
    v = sorted(v)
    if not v:
        return float("nan")
    p = q * (len(v) - 1)
    i = int(p)
    j = min(i + 1, len(v) - 1)
    return v[i] + (p - i) * (v[j] - v[i])


def failure_kind(reason):
    if "blocked" in reason:
        return "blocked edge, destination cut off"
    if "after the budget" in reason:
        return "late"
    if "collision" in reason:
        return "collision"
    if "constraints violated" in reason:
        return "constraint violated on the executed path"
    return reason or "other"


def table(groups):
    head = "| group | missions | success | " + " | ".join(
        f"{label} (q1 / median / q3)" for _, label, _ in METRICS) + " |"
    print(head)
    print("|" + "---|" * (3 + len(METRICS)))
    for name, rows in groups:
        ok = sum(r["success"] == "true" for r in rows)
        cells = []
        for key, _, digits in METRICS:
            v = [float(r[key]) for r in rows]
            cells.append(" / ".join(f"{quantile(v, q):.{digits}f}" for q in (0.25, 0.5, 0.75)))
        print(f"| {name} | {len(rows)} | {ok} ({100 * ok / len(rows):.0f} %) | " + " | ".join(cells) + " |")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    with open(sys.argv[1], newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{sys.argv[1]}: no rows")
    if "--all" in sys.argv[2:]:
        groups = [("all", rows)]
    else:
        by = defaultdict(list)
        for r in rows:
            by[(r["tar"], r["orpp"])].append(r)
        groups = [(f"{t} / {o}", v) for (t, o), v in by.items()]
    table(groups)
    kinds = Counter(failure_kind(r["failure"]) for r in rows if r["success"] != "true")
    if kinds:
        print("\nFailures: " + "; ".join(f"{n} {k}" for k, n in kinds.most_common()))


if __name__ == "__main__":
    main()
