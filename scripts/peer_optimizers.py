#!/usr/bin/env python3
"""Compare ARMSP-rs's metaheuristics with peer libraries on equal evaluation budgets.

Runs `armsp optimize` (pso, de, fa, bbo, ga with the thesis's parameters; lshade with the
paper's, the crate's general-purpose default) and two peers -- SciPy's
`differential_evolution` and PySwarms' `GlobalBestPSO` -- on 10-D Rastrigin, Rosenbrock and
Ackley, 25 seeds each, every run limited to the same number of objective evaluations, and
prints a Markdown table of the medians (also written to docs/generated/optimizers.md).

The script makes its own virtual environment (scripts/.venv-peers) on first use.

    python3 scripts/peer_optimizers.py [--evals 20000] [--seeds 25] [--dim 10]
"""
import argparse
import json
import os
import subprocess
import sys
import venv

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.join(ROOT, "scripts", ".venv-peers")
PEERS = ["scipy==1.15.3", "pyswarms==1.3.0", "numpy<2.3"]


def ensure_venv():
    py = os.path.join(VENV, "bin", "python")
    if not os.path.exists(py):
        print(f"creating {VENV}", file=sys.stderr)
        venv.create(VENV, with_pip=True)
        subprocess.check_call([py, "-m", "pip", "install", "-q", *PEERS])
    return py


PEER_CODE = r'''
import json, sys, numpy as np
from scipy.optimize import differential_evolution
import pyswarms as ps
import logging
logging.disable(logging.CRITICAL)

def rastrigin(x): return 10 * len(x) + np.sum(x * x - 10 * np.cos(2 * np.pi * x))
def rosenbrock(x): return np.sum(100 * (x[1:] - x[:-1] ** 2) ** 2 + (1 - x[:-1]) ** 2)
def ackley(x):
    d = len(x)
    return -20 * np.exp(-0.2 * np.sqrt(np.sum(x * x) / d)) - np.exp(np.sum(np.cos(2 * np.pi * x)) / d) + 20 + np.e
FUNCS = {"rastrigin": (rastrigin, 5.12), "rosenbrock": (rosenbrock, 5.0), "ackley": (ackley, 32.768)}

name, dim, evals, seeds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
f, r = FUNCS[name]
out = {"scipy-de": [], "pyswarms-gbest": [], "scipy-de-nfev": [], "pyswarms-nfev": []}
popsize = 15  # SciPy's default multiplier: 15 * dim members
members = popsize * dim
maxiter = evals // members - 1
for s in range(seeds):
    res = differential_evolution(f, [(-r, r)] * dim, popsize=popsize, maxiter=maxiter, tol=0, atol=0,
                                 polish=False, seed=s)
    out["scipy-de"].append(float(res.fun)); out["scipy-de-nfev"].append(int(res.nfev))
    np.random.seed(s)
    n = 50
    opt = ps.single.GlobalBestPSO(n_particles=n, dimensions=dim,
                                  options={"c1": 1.49445, "c2": 1.49445, "w": 0.729},
                                  bounds=(np.full(dim, -r), np.full(dim, r)))
    cost, _ = opt.optimize(lambda X: np.array([f(x) for x in X]), iters=evals // n, verbose=False)
    out["pyswarms-gbest"].append(float(cost)); out["pyswarms-nfev"].append(n * (evals // n))
print(json.dumps(out))
'''


def median(v):
    v = sorted(v)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--evals", type=int, default=20000)
    ap.add_argument("--seeds", type=int, default=25)
    ap.add_argument("--dim", type=int, default=10)
    ap.add_argument("--armsp", default=os.path.join(ROOT, "target", "release", "armsp"))
    a = ap.parse_args()
    if not os.path.exists(a.armsp):
        subprocess.check_call(["cargo", "build", "--release", "-p", "armsp"], cwd=ROOT)
    py = ensure_venv()
    funcs = ["rastrigin", "rosenbrock", "ackley"]
    ours = ["pso", "de", "fa", "bbo", "ga", "lshade"]
    # Our solvers with non-thesis parameter files from configs/optimize/.
    tuned = {"de-best": ("de", "configs/optimize/de-best.toml"),
             "pso-standard": ("pso", "configs/optimize/pso-standard.toml")}
    table = {}
    for fn in funcs:
        row = {}
        for col in ours + list(tuned):
            alg, params = tuned.get(col, (col, None))
            extra = ["--params", os.path.join(ROOT, params)] if params else []
            vals = []
            for s in range(a.seeds):
                o = json.loads(subprocess.check_output([a.armsp, "optimize", "--algorithm", alg, "--function", fn,
                                                        "--dim", str(a.dim), "--max-evals", str(a.evals),
                                                        "--seed", str(s), "--json", *extra]))
                assert o["evals"] <= a.evals
                vals.append(o["best_value"])
            row[col] = median(vals)
        peer = json.loads(subprocess.check_output([py, "-c", PEER_CODE, fn, str(a.dim), str(a.evals), str(a.seeds)]))
        assert max(peer["scipy-de-nfev"]) <= a.evals, peer["scipy-de-nfev"]
        row["scipy-de"] = median(peer["scipy-de"])
        row["pyswarms-gbest"] = median(peer["pyswarms-gbest"])
        table[fn] = row
        print(f"{fn}: done", file=sys.stderr)
    ours = ours + list(tuned)
    cols = ours + ["scipy-de", "pyswarms-gbest"]
    defaults = ["pso", "de", "fa", "bbo", "ga", "lshade"]
    lines = [f"Median best value over {a.seeds} seeds, {a.dim}-D, {a.evals} evaluations per run "
             f"(`python3 scripts/peer_optimizers.py --evals {a.evals} --seeds {a.seeds} --dim {a.dim}`). "
             "pso … ga: thesis defaults; lshade: the paper's defaults (the crate's general-purpose default); "
             "de-best, pso-standard: parameter files in configs/optimize/.", "",
             "| function | " + " | ".join(cols) + " | best of ours vs best peer | best default of ours vs scipy-de |",
             "|---|" + "---|" * (len(cols) + 2)]
    for fn in funcs:
        row = table[fn]
        best_ours = min(row[c] for c in ours)
        best_peer = min(row["scipy-de"], row["pyswarms-gbest"])
        verdict = "matches or beats" if best_ours <= best_peer * (1 + 1e-9) + 1e-12 else "behind"
        best_default = min(row[c] for c in defaults)
        vs_scipy = "matches or beats" if best_default <= row["scipy-de"] * (1 + 1e-9) + 1e-12 else "behind"
        lines.append(f"| {fn} | " + " | ".join(f"{row[c]:.3g}" for c in cols) + f" | {verdict} | {vs_scipy} |")
    text = "\n".join(lines) + "\n"
    os.makedirs(os.path.join(ROOT, "docs", "generated"), exist_ok=True)
    with open(os.path.join(ROOT, "docs", "generated", "optimizers.md"), "w") as fh:
        fh.write(text)
    print(text)


if __name__ == "__main__":
    main()
