#!/usr/bin/env python3
"""Classifies every failed mission of Monte Carlo runs down to a mechanism (issue #9).

Each failure of `runs.csv` is flown again with `armsp run --config CONFIG --seed SEED --tar T
--orpp O` (a Monte Carlo mission is a pure function of its seed and pair, whatever the thread
count) and its `mission.json` is read:

- late: the leg that overran its expectation most (actual − expected, its first plan's time
  against the expectation, re-plans, plans not adopted, the nearest obstacle to its end
  waypoint when it began), the reserve of the last route planned before the destination
  (route budget − route planned time), and how the lateness splits between that leg and the
  rest; mechanism `blocked-turned-back` when edges were found blocked and on at least one
  leg the vehicle flew part of the way and turned back, `blocked-edges` when edges were
  found blocked and no leg was turned back on, `detour-leg` when one leg's overrun exceeds
  the lateness plus the last reserve, `first-plan-detour` when that leg's first plan was
  already 1.5× its expectation, else `accumulated` (small overruns of several legs);
- collision: the leg, the obstacles within 2 radii of the flown track at its end, their kinds;
- limit-broken: the leg and the limit (surge, sway, pitch, depth, current …) with its amount;
- destination-cut-off / not-reached: the route reasons that removed edges;
- exhausted (the endurance ran out in flight, the vehicle stopped where it was): the leg, the
  time, the distance left to the leg's target, edges found blocked and legs turned back;
- stopped (the vehicle stopped at a waypoint, its way home expected past its endurance): the
  waypoint, the time, the way home's expected time, the endurance, and how many edges had
  been found blocked.

Usage:
    python3 scripts/failure_catalogue.py --bin target/release/armsp \\
        --config configs/chapter5-montecarlo.toml --out catalogue DIR/runs.csv [...]
writes `catalogue/failures.csv` and `catalogue/failures.md` (one row per failure, then the
counts per mechanism). Only the standard library is needed.
"""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
from collections import Counter
from concurrent.futures import ThreadPoolExecutor


def fly(binary, config, row, workdir):
    out = os.path.join(workdir, f"m{row['item']}-{row['tar']}-{row['orpp']}-{row['run']}")
    cmd = [binary, "run", "--config", config, "--seed", row["seed"], "--tar", row["tar"],
           "--orpp", row["orpp"], "--pictures", "none", "--threads", "1", "--out", out]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(out, "mission.json")) as f:
        return json.load(f), " ".join(cmd[1:-2])


def nearest_obstacle(leg):
    """Clearance (centre distance − radius) from the leg's end waypoint to the nearest obstacle
    at the leg's start, and that obstacle's kind and id."""
    ex = leg["execution"]
    pts = ex["samples"]
    if not pts:
        return None
    end = pts[-1]["p"] if "p" in pts[-1] else None
    if end is None:
        end = [pts[-1]["x"], pts[-1]["y"], pts[-1].get("z", 0.0)]
    best = None
    for o in ex["obstacles_start"]:
        c = o["centre"]
        d = math.dist(c[:2], end[:2]) - o["radius_m"]
        if best is None or d < best[0]:
            best = (d, o["kind"], o["id"])
    return best


def late(m):
    legs = m["legs"]
    s = m["summary"]
    lateness = -s["residual_time_s"]
    over = [(l["actual_time_s"] - l["expected_time_s"], i) for i, l in enumerate(legs)]
    worst, wi = max(over)
    leg = legs[wi]
    ex = leg["execution"]
    first = ex["plans"][0]["eval"]["time_s"] if ex["plans"] else float("nan")
    not_adopted = sum(1 for p in ex["plans"] if not p["adopted"])
    # The reserve when the last route was planned.
    last = m["routes"][-1]
    reserve = last["budget_s"] - last["planned_time_s"]
    near = nearest_obstacle(leg)
    first_ratio = (first + leg["task_time_s"]) / leg["expected_time_s"]
    blocked = [r for r in m["routes"] if r.get("cause", {}).get("kind", "").startswith("blocked")]
    returned = sum(1 for l in legs if l["execution"].get("returned"))
    if blocked:
        mech = "blocked-turned-back" if returned else "blocked-edges"
    elif worst > lateness + max(reserve, 0.0):
        mech = "first-plan-detour" if first_ratio > 1.5 else "detour-leg"
    else:
        mech = "accumulated"
    positive = sorted((o for o, _ in over if o > 0), reverse=True)
    return mech, {
        "blocked_edges": len(blocked),
        "first_block_s": round(blocked[0]["t_s"]) if blocked else None,
        "returned_legs": returned,
        "lateness_s": round(lateness, 1),
        "worst_leg": f"{leg['from']}-{leg['to']}",
        "worst_leg_index": wi,
        "legs": len(legs),
        "worst_overrun_s": round(worst, 1),
        "worst_ratio": round(leg["actual_time_s"] / leg["expected_time_s"], 2),
        "first_plan_ratio": round(first_ratio, 2),
        "replans": ex["replans"],
        "plans_not_adopted": not_adopted,
        "last_reserve_s": round(reserve, 1),
        "overrun_sum_s": round(sum(positive), 1),
        "legs_over_10pct": sum(1 for l in legs if l["actual_time_s"] > 1.1 * l["expected_time_s"]),
        "nearest_obstacle_m": None if near is None else round(near[0], 1),
        "nearest_obstacle_kind": None if near is None else near[1],
    }


def limits(m):
    for i, l in enumerate(m["legs"]):
        v = {k: x for k, x in l["execution"]["true_violations"].items() if x}
        if v:
            k = max(v, key=v.get)
            return f"limit-{k}", {"leg": f"{l['from']}-{l['to']}", "leg_index": i,
                                  "limit": k, "amount": round(v[k], 4),
                                  "replans": l["execution"]["replans"]}
    return "limit-unknown", {}


def collision(m):
    """The first contact: the obstacle, whether the path in force knew of it, and whether the
    obstacle sat on the leg's target when the leg ended."""
    for i, l in enumerate(m["legs"]):
        ex = l["execution"]
        contacts = ex.get("contacts") or []
        if not ex["collisions"]:
            continue
        if not contacts:
            return "collision", {"leg": f"{l['from']}-{l['to']}", "collisions": ex["collisions"]}
        c = contacts[0]
        end = ex["samples"][-1]
        o_end = next(o for o in ex["obstacles_end"] if o["id"] == c["obstacle"])
        on_target = math.dist([end["x"], end["y"], end["z"]], o_end["centre"]) < o_end["radius_m"]
        if on_target:
            mech = "collision-obstacle-on-target"
        elif c["predicted"] is None:
            mech = "collision-unsensed-when-planned"
        else:
            mech = "collision-inside-prediction"
        info = {"leg": f"{l['from']}-{l['to']}", "leg_index": i, "collisions": ex["collisions"],
                "obstacle": c["obstacle"], "kind": c["kind"], "depth_m": round(c["depth_m"], 1),
                "radius_m": round(c["radius_m"], 1), "t_s": round(c["t_s"]),
                "path_planned_at_s": round(c["path_planned_at_s"]),
                "replans_before": c["replans_before"],
                "plans_not_adopted": sum(1 for p in ex["plans"] if not p["adopted"])}
        if c["predicted"] is not None:
            info["prediction_error_m"] = round(math.dist(c["predicted"][0], c["true_centre"]), 1)
            info["predicted_boundary_m"] = round(c["predicted"][1], 1)
            info["sensed_at_s"] = round(c["sensed_at_s"])
        return mech, info
    return "collision", {}


def cut_off(m):
    reasons = [r["reason"] for r in m["routes"] if r.get("cause", {}).get("kind") != "slow-leg"]
    return "cut-off", {"route_reasons": " | ".join(reasons[-3:])}


def classify(m):
    kind = (m["summary"].get("failure") or {}).get("kind", "")
    # A mission that collided is a collision whatever else it is (the binary before the
    # precedence change reported late or cut off first).
    if m["summary"]["collisions"] > 0:
        return collision(m)
    if kind == "late":
        return late(m)
    if kind == "limits-broken":
        return limits(m)
    if kind == "collisions":
        return collision(m)
    if kind == "stopped":
        f = m["summary"]["failure"]
        blocked = [r for r in m["routes"] if r.get("cause", {}).get("kind", "").startswith("blocked")]
        return "stopped", {"at": f["at"], "t_s": round(f["t_s"]),
                           "home_s": None if f["home_s"] is None else round(f["home_s"]),
                           "endurance_s": round(f["endurance_s"]), "blocked_edges": len(blocked),
                           "returned_legs": sum(1 for l in m["legs"] if l["execution"].get("returned"))}
    if kind == "exhausted":
        f = m["summary"]["failure"]
        blocked = [r for r in m["routes"] if r.get("cause", {}).get("kind", "").startswith("blocked")]
        return "exhausted-in-flight", {"leg": "%d-%d" % tuple(f["leg"]), "t_s": round(f["t_s"]),
                                       "to_target_m": round(f["to_target_m"]),
                                       "blocked_edges": len(blocked),
                                       "returned_legs": sum(1 for l in m["legs"] if l["execution"].get("returned"))}
    return kind or "unknown", cut_off(m)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="target/release/armsp")
    ap.add_argument("--config", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    rows = []
    for path in a.runs:
        with open(path) as f:
            for r in csv.DictReader(f):
                if r["success"] != "true":
                    r["source"] = os.path.dirname(path) or "."
                    rows.append(r)
    os.makedirs(a.out, exist_ok=True)
    results = []
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(a.jobs) as pool:
        flown = list(pool.map(lambda r: fly(a.bin, a.config, r, tmp), rows))
        for r, (m, cmd) in zip(rows, flown):
            if m["summary"]["success"]:
                print(f"warning: {cmd} succeeds when flown again", file=sys.stderr)
            mech, info = classify(m)
            results.append({"source": r["source"], "run": r["run"], "tar": r["tar"],
                            "orpp": r["orpp"], "seed": r["seed"], "cause": r["cause"],
                            "mechanism": mech, "command": "armsp " + cmd,
                            "details": json.dumps(info, sort_keys=True)})
    with open(os.path.join(a.out, "failures.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(results[0].keys()) if results else ["source"])
        w.writeheader()
        w.writerows(results)
    counts = Counter(r["mechanism"] for r in results)
    with open(os.path.join(a.out, "failures.md"), "w") as f:
        total = sum(1 for p in a.runs for _ in open(p)) - len(a.runs)
        f.write(f"{len(results)} failures of {total} missions\n\n| mechanism | failures |\n|---|---|\n")
        for k, n in counts.most_common():
            f.write(f"| {k} | {n} |\n")
        f.write("\n| source | run | pair | cause | mechanism | details |\n|---|---|---|---|---|---|\n")
        for r in results:
            f.write(f"| {r['source']} | {r['run']} | {r['tar']}/{r['orpp']} | {r['cause']} | "
                    f"{r['mechanism']} | `{r['details']}` |\n")
    print(open(os.path.join(a.out, "failures.md")).read())


if __name__ == "__main__":
    main()
