#!/usr/bin/env python3
"""What turning back to a neighbour of the leg's target could save, estimated from flown missions.

Usage: python3 scripts/turn_back_estimate.py MISSION_JSON...

Each argument is the `mission.json` of `armsp run --out DIR` for a mission that arrived late
(docs/reliability.md lists how the late arrivals of a Monte Carlo are flown again). For every
leg the vehicle turned back on, the estimate compares what the mission did (the way back to the
leg's start, then the fastest way home from there) with a refuge at a neighbour of the leg's
target: the straight line from where the vehicle turned to that neighbour at the network's speed,
then the fastest way home from there. Both ways home are the network's straight, still-water
edge times without the leg's edge (and without the target when an obstacle covered it). A late
arrival counts as "in time" when the saving exceeds its lateness. The estimate is optimistic (a
straight line may cross land or an obstacle, and the real ways home are slower); it is a
screening, not a result: docs/MODEL.md "Turning back to a neighbour" has what the built rule
measured.
"""
import heapq
import json
import math
import sys


def dijkstra(adj, src, avoid_nodes, avoid_edges):
    dist = {src: 0.0}
    pq = [(0.0, src)]
    while pq:
        d, u = heapq.heappop(pq)
        if d > dist.get(u, math.inf):
            continue
        for v, t in adj[u]:
            if v in avoid_nodes or (min(u, v), max(u, v)) in avoid_edges:
                continue
            if d + t < dist.get(v, math.inf):
                dist[v] = d + t
                heapq.heappush(pq, (d + t, v))
    return dist


def main(paths):
    legs_seen = in_time = 0
    for path in paths:
        with open(path) as f:
            m = json.load(f)
        late = -m["summary"]["residual_time_s"]
        net = m["network"]
        nodes = {n["id"]: n for n in net["nodes"]}
        pos_of = {k: (n["x"], n["y"], n["z"]) for k, n in nodes.items()}
        u, dest = net["speed_mps"], net["destination"]
        adj = {k: [] for k in nodes}
        for e in net["edges"]:
            a, b = e["from"], e["to"]
            t = math.dist(pos_of[a], pos_of[b]) / u
            adj[a].append((b, t))
            adj[b].append((a, t))
        for i, leg in enumerate(m["legs"]):
            ex = leg["execution"]
            back = ex.get("returned")
            if not back:
                continue
            # The leg's target: the waypoint nearest the end of its first plan.
            end = ex["plans"][0]["points"][-1]
            j = min(nodes, key=lambda k: math.dist(pos_of[k][:2], end[:2]))
            a = leg["from"]
            into = back["at_s"] - leg["t_start_s"]
            way_back = leg["actual_time_s"] - into
            flown = [s for s in ex["samples"] if s["t"] <= into + 1e-6] or ex["samples"][:1]
            at = (flown[-1]["x"], flown[-1]["y"], flown[-1]["z"])
            avoid_nodes = {j} if back["target_covered"] and j != dest else set()
            avoid_edges = {(min(a, j), max(a, j))}
            home_from_a = dijkstra(adj, a, avoid_nodes, avoid_edges).get(dest, math.inf)
            did = way_back + home_from_a
            best = (did, a)
            for c, _ in adj[j]:
                if c in avoid_nodes or c == a:
                    continue
                home = dijkstra(adj, c, avoid_nodes, avoid_edges).get(dest, math.inf)
                best = min(best, (math.dist(at, pos_of[c]) / u + home, c))
            save = did - best[0] if math.isfinite(did) else 0.0
            legs_seen += 1
            ok = save > late
            in_time += ok
            print(f"{path}: leg {i} {a} -> {j}, turned {into:.0f} s in, late {late:.0f} s, "
                  f"refuge {best[1]}, saves {save:.0f} s{'  (in time)' if ok else ''}")
    print(f"{legs_seen} turned-back legs; the saving exceeds the lateness on {in_time}")


if __name__ == "__main__":
    main(sys.argv[1:])
