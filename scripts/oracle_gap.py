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

# (label, scenario, algorithm, edits): an edit replaces `key = …` inside `[table]`, or adds it.
VARIANTS = [
    ("scenario 1 (scenario 3's leg, no obstacles)", 1, "de", {}),
    ("scenario 3 as shipped", 3, "de", {}),
    ("scenario 4 as shipped", 4, "bbo", {}),
    ("scenario 4 as shipped", 4, "de", {}),
    ("scenario 4, risk weight 0", 4, "bbo", {("orpp.penalty", "risk"): "0.0"}),
    ("scenario 4, risk weight 0", 4, "de", {("orpp.penalty", "risk"): "0.0"}),
    ("scenario 4, no obstacles", 4, "bbo",
     {("obstacles", "quasi_static"): "0", ("obstacles", "moving"): "0", ("obstacles", "current_driven"): "0"}),
    ("scenario 4, no obstacles, risk weight 0", 4, "bbo",
     {("obstacles", "quasi_static"): "0", ("obstacles", "moving"): "0", ("obstacles", "current_driven"): "0",
      ("orpp.penalty", "risk"): "0.0"}),
    ("scenario 4, no obstacles, 9 control points", 4, "bbo",
     {("obstacles", "quasi_static"): "0", ("obstacles", "moving"): "0", ("obstacles", "current_driven"): "0",
      ("orpp", "control_points"): "9"}),
    ("scenario 4, no obstacles, 11 control points", 4, "bbo",
     {("obstacles", "quasi_static"): "0", ("obstacles", "moving"): "0", ("obstacles", "current_driven"): "0",
      ("orpp", "control_points"): "11"}),
]


def edited(text, edits):
    """`text` (a TOML file of `key = value` lines under `[table]` headers) with `edits` made."""
    lines = text.splitlines()
    done = set()
    table = ""
    out = []
    for line in lines:
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            # Keys of the table just left that it did not have yet go at its end.
            out += [f"{k} = {v}" for (t, k), v in edits.items() if t == table and (t, k) not in done]
            done |= {(t, k) for (t, k) in edits if t == table}
            table = s.strip("[]").strip()
        key = s.split("=")[0].strip() if "=" in s and not s.startswith("#") else None
        if key is not None and (table, key) in edits:
            out.append(f"{key} = {edits[(table, key)]}")
            done.add((table, key))
            continue
        out.append(line)
    out += [f"{k} = {v}" for (t, k), v in edits.items() if t == table and (t, k) not in done]
    done |= {(t, k) for (t, k) in edits if t == table}
    # Tables the file does not have at all.
    for t in sorted({t for (t, _) in edits} - {t for (t, _) in done}):
        out.append(f"\n[{t}]")
        out += [f"{k} = {v}" for (tt, k), v in edits.items() if tt == t]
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
