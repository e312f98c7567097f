#!/usr/bin/env python3
"""Where the ORPP's gap to the oracle comes from: executed / oracle per seed for variants of the
thesis scenarios (docs/orpp_study.md, "What is left of the gap in scenarios 3 and 4").

    python3 scripts/oracle_gap.py [--armsp target/release/armsp] [--seeds 20] [--jobs 2]

Each variant is a scenario file of `configs/orpp/` with a few keys changed (no obstacles, the
risk weight at 0, more control points), written to a temporary directory; every seed is flown
with `armsp orpp --config FILE --algorithm A --seed S --oracle --json`, whose oracle is that of
the variant's own world. Prints one Markdown row per variant and algorithm: the median and the
range of `path_time_s / oracle_time_s` over the seeds (a failed leg ranks above every flown
one in the median), the feasible legs, and the median
`oracle_bias_s` relative to the oracle's time. Only the standard library is needed; the oracle
makes each leg take seconds of CPU.
"""

import argparse
import json
import os
import statistics
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# (label, scenario, algorithm, edits): each edit sets `key = value` in `[table]`.
NO_OBSTACLES = {("obstacles", "quasi_static"): "0", ("obstacles", "moving"): "0",
                ("obstacles", "current_driven"): "0"}
NO_RISK = {("orpp.penalty", "risk"): "0.0"}
VARIANTS = [
    ("scenario 1 (scenario 3's leg, no obstacles)", 1, "de", {}),
    ("scenario 3 as shipped", 3, "de", {}),
    ("scenario 4 as shipped", 4, "bbo", {}),
    ("scenario 4 as shipped", 4, "de", {}),
    ("scenario 4, risk weight 0", 4, "bbo", NO_RISK),
    ("scenario 4, risk weight 0", 4, "de", NO_RISK),
    ("scenario 4, no obstacles", 4, "bbo", NO_OBSTACLES),
    ("scenario 4, no obstacles, risk weight 0", 4, "bbo", NO_OBSTACLES | NO_RISK),
    ("scenario 4, no obstacles, 9 control points", 4, "bbo",
     NO_OBSTACLES | {("orpp", "control_points"): "9"}),
    ("scenario 4, no obstacles, 11 control points", 4, "bbo",
     NO_OBSTACLES | {("orpp", "control_points"): "11"}),
]


def edited(text, edits):
    """`text` (a TOML file of `key = value` lines under `[table]` headers) with `edits` made:
    a key the table has is replaced, one it lacks is added at its end, a table the file lacks
    is added at the end of the file."""
    tables = {}  # table → its lines, in the file's order ("" before the first header)
    order = [""]
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            order.append(s.strip("[]").strip())
            tables[order[-1]] = [line]
            continue
        tables.setdefault(order[-1], []).append(line)
    for t in {t for t, _ in edits}:
        if t not in tables:
            order.append(t)
            tables[t] = ["", f"[{t}]"]
    out = []
    for t in order:
        lines = tables.get(t, [])
        for (et, key), value in edits.items():
            if et != t:
                continue
            at = [i for i, l in enumerate(lines)
                  if not l.strip().startswith("#") and l.split("=")[0].strip() == key and "=" in l]
            if at:
                lines[at[0]] = f"{key} = {value}"
            else:
                # After the table's last non-blank line.
                end = max((i for i, l in enumerate(lines) if l.strip()), default=-1) + 1
                lines.insert(end, f"{key} = {value}")
        out += lines
    return "\n".join(out) + "\n"


def fly(armsp, path, alg, seed):
    p = subprocess.run(
        [armsp, "orpp", "--config", path, "--algorithm", alg, "--seed", str(seed), "--oracle", "--json",
         "--threads", "1"],
        capture_output=True, text=True,
    )
    if p.returncode != 0:
        raise RuntimeError(f"{path} seed {seed}: {p.stderr.strip()}")
    return json.loads(p.stdout)[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--armsp", default=os.path.join(ROOT, "target", "release", "armsp"))
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    a = ap.parse_args()
    print("| variant | algorithm | executed / oracle, median (range) | feasible | median oracle bias |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work, ThreadPoolExecutor(a.jobs) as pool:
        for i, (label, scenario, alg, edits) in enumerate(VARIANTS):
            text = open(os.path.join(ROOT, "configs", "orpp", f"scenario{scenario}.toml")).read()
            path = os.path.join(work, f"variant{i}.toml")
            with open(path, "w") as f:
                f.write(edited(text, edits))
            legs = list(pool.map(lambda s: fly(a.armsp, path, alg, s), range(1, a.seeds + 1)))
            # A leg that failed (or has no oracle) ranks above every flown one in the median.
            ratios = [l["path_time_s"] / l["oracle_time_s"] if l["feasible"] and l["oracle_time_s"]
                      else float("inf") for l in legs]
            flown = [r for r in ratios if r != float("inf")]
            bias = [abs(l["oracle_bias_s"]) / l["oracle_time_s"] for l in legs if l["oracle_time_s"]]
            med = statistics.median(ratios)
            cell = (f"{med:.3f}" if med != float("inf") else "failed") + (
                f" ({min(flown):.3f}–{max(flown):.3f})" if flown else "")
            bias_cell = f"{100 * statistics.median(bias):.2f} %" if bias else "—"
            print(f"| {label} | {alg} | {cell} | {len(flown)} / {len(legs)} | {bias_cell} |", flush=True)


if __name__ == "__main__":
    main()
