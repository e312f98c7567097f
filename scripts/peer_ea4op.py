#!/usr/bin/env python3
"""EA4OP (op-solver) and `armsp tar` side by side on OPLib instances: score and CPU.

    python3 scripts/peer_ea4op.py --solver PATH/op-solver --published FILE.json \
        [--seeds 3] [--algorithms aco,ga,bbo,pso] [--armsp target/release/armsp]
        [--config FILE] INSTANCE...

Every instance (an `.oplib` file) is solved by EA4OP (`op-solver opt --op-exact 0 --seed S`)
and by each `armsp tar` algorithm (`--objective max-weight --threads 1 --seed S`), seeds
1..SEEDS (with `--config FILE`, its `[tar]` table). EA4OP's score is read from the
`stats.json` it writes (the last record, its final population's best); its CPU is the process's user + system time. Ours is the run's own thread
CPU (`cpu_s` of `--json`, the search without reading the file) and its score the route's
weight. `--published` (optional) is a JSON object `{instance: {"ea4op_score": …}}`, such as
`../shared/data/benchmarks/oplib/ea4op_published.json`, for the published column.

Prints a Markdown table: per instance the published score, EA4OP's best and median score and
median CPU, and per algorithm of ours the best and median score and median CPU; then a summary
line (instances where our best of all runs reaches the published score; where our fastest
algorithm's median CPU is at most EA4OP's). scripts/peer_ea4op.sh builds op-solver first.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ea4op_run(solver, instance, seed, workdir):
    """One EA4OP run in `workdir` (op-solver writes stats.json and prob.sol there)."""
    stats = os.path.join(workdir, "stats.json")
    if os.path.exists(stats):
        os.remove(stats)
    proc = subprocess.Popen(
        [solver, "opt", "--op-exact", "0", "--seed", str(seed), os.path.abspath(instance)],
        cwd=workdir,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    _, status, usage = os.wait4(proc.pid, 0)
    if status != 0:
        raise RuntimeError(f"op-solver failed on {instance} (status {status})")
    cpu = usage.ru_utime + usage.ru_stime
    text = open(stats).read()
    dec, i, records = json.JSONDecoder(), 0, []
    while True:
        while i < len(text) and text[i].isspace():
            i += 1
        if i >= len(text):
            break
        obj, i = dec.raw_decode(text, i)
        records.append(obj)
    if not records:
        raise RuntimeError(f"op-solver wrote no statistics for {instance}")
    return records[-1]["sol"]["val"], cpu


class Refused(Exception):
    """`armsp tar` refused the file (its message)."""


def armsp_run(armsp, instance, algorithm, seed, config=None):
    extra = ["--config", config] if config else []
    p = subprocess.run(
        [armsp, "tar", "--network", instance, "--objective", "max-weight", "--threads", "1",
         "--algorithm", algorithm, "--seed", str(seed), "--json"] + extra,
        capture_output=True, text=True,
    )
    if p.returncode != 0:
        raise Refused(p.stderr.strip().splitlines()[-1] if p.stderr.strip() else f"exit {p.returncode}")
    r = json.loads(p.stdout)[0]
    return r["weight"], r["cpu_s"]


def fmt_score(v):
    return f"{v:.0f}" if float(v).is_integer() else f"{v:.1f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--solver", required=True, help="op-solver binary")
    ap.add_argument("--armsp", default=os.path.join(ROOT, "target", "release", "armsp"))
    ap.add_argument("--published", help="JSON of published EA4OP scores")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--algorithms", default="aco,ga,bbo,pso")
    ap.add_argument("--config", help="a TOML file whose [tar] table sets our planner (armsp tar --config)")
    ap.add_argument("instances", nargs="+")
    a = ap.parse_args()
    published = json.load(open(a.published)) if a.published else {}
    algs = a.algorithms.split(",")
    seeds = range(1, a.seeds + 1)
    head = ["instance", "n", "published", "EA4OP best / median", "EA4OP CPU ms"]
    for alg in algs:
        head += [f"{alg} best / median", f"{alg} CPU ms"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    reach = faster = total = refused = ea4op_failed = 0
    with tempfile.TemporaryDirectory() as work:
        for inst in a.instances:
            name = os.path.basename(inst).removesuffix(".oplib")
            n = next((int(l.split(":")[1]) for l in open(inst) if l.startswith("DIMENSION")), 0)
            pub = published.get(name, {}).get("ea4op_score")
            row = [name, str(n), fmt_score(pub) if pub is not None else "—"]
            try:
                ea = [ea4op_run(a.solver, inst, s, work) for s in seeds]
            except RuntimeError as e:
                # op-solver crashes on some files (e.g. brazil58's UPPER_ROW matrix): ours
                # still run, against the published score alone.
                ea, ea_failed = [], str(e)
            if ea:
                ea_scores = [s for s, _ in ea]
                ea_cpu = statistics.median(c for _, c in ea)
                row += [f"{fmt_score(max(ea_scores))} / {fmt_score(statistics.median(ea_scores))}",
                        f"{1000 * ea_cpu:.0f}"]
            else:
                ea_scores, ea_cpu = [], None
                ea4op_failed += 1
                row += [f"failed ({ea_failed.split('(')[-1].rstrip(')')})", "—"]
            best_all, cpu_medians = float("-inf"), []
            try:
                runs_by_alg = [[armsp_run(a.armsp, inst, alg, s, a.config) for s in seeds]
                               for alg in algs]
            except Refused as e:
                refused += 1
                print("| " + " | ".join(row + [f"refused: {e}"]) + " |", flush=True)
                continue
            for runs in runs_by_alg:
                scores = [s for s, _ in runs]
                cpu = statistics.median(c for _, c in runs)
                cpu_medians.append(cpu)
                best_all = max(best_all, max(scores))
                row += [f"{fmt_score(max(scores))} / {fmt_score(statistics.median(scores))}",
                        f"{1000 * cpu:.0f}"]
            target = pub if pub is not None else max(ea_scores, default=float("-inf"))
            total += 1
            reach += best_all >= target
            faster += ea_cpu is not None and min(cpu_medians) <= ea_cpu
            print("| " + " | ".join(row) + " |", flush=True)
    print(f"\n{total} instances: our best of all runs ≥ {'published' if published else 'EA4OP best'} "
          f"on {reach}; our fastest algorithm's median CPU ≤ EA4OP's on {faster}"
          + (f"; {refused} more refused by armsp" if refused else "")
          + (f"; EA4OP failed on {ea4op_failed}" if ea4op_failed else "") + ".")


if __name__ == "__main__":
    sys.exit(main())
