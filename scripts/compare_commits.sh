#!/usr/bin/env bash
# Compares the cost and outcome of this checkout with another commit, both built and run now on
# this machine (timings differ 3x between machines, so only a same-run comparison means much).
#
#   scripts/compare_commits.sh BASE [SEEDS] [MC_RUNS] [RUN_REPEATS] [MC_ALL_RUNS]
#
# BASE is any commit (e.g. 3c3be9d). It is built in a temporary git worktree (release profile)
# and this checkout is built in place; then both binaries run the same commands:
#   1. `armsp orpp` on scenario 4 with re-planning off, each algorithm, seeds 1..SEEDS (default
#      5): the CPU of the leg's first plan (`cpu_s` of the JSON);
#   2. the same legs with the scenario's re-planning at every field update: the full run's CPU
#      (`cpu_s`) and the CPU per re-plan, (cpu_s − first plan's cpu_s) / replan_attempts;
#   3. the default mission, `armsp run --out DIR`, RUN_REPEATS times (default 5): median wall;
#   4. `armsp montecarlo --runs MC_RUNS` (default 20) on configs/chapter5-montecarlo.toml with
#      TAR pso / ORPP de: process CPU per mission, and successes;
#   5. the chapter-5 Monte Carlo as experiment 2 runs it, every TAR x ORPP pair (16) on
#      MC_ALL_RUNS worlds (default 5, 80 missions): process CPU per mission, successes, and the
#      planning CPU per mission (runs.csv's cpu_tar_s + cpu_orpp_s) of each ORPP algorithm.
# It prints each measure for both and the ratio BASE / this checkout.
#
# Commits before the pure-Rust default build (SPEC §6) need CMake, a C++ compiler and libclang
# to build, because their TAR had the HiGHS exact reference on by default. BASE_BIN=PATH uses an
# armsp binary already built from BASE instead of building it again.
set -euo pipefail

BASE=${1:?usage: scripts/compare_commits.sh BASE [SEEDS] [MC_RUNS] [RUN_REPEATS] [MC_ALL_RUNS]}
SEEDS=${2:-5}
MC_RUNS=${3:-20}
REPEATS=${4:-5}
MC_ALL=${5:-5}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/armsp-compare.XXXXXX")
trap 'git -C "$ROOT" worktree remove --force "$WORK/base" >/dev/null 2>&1 || true; rm -rf "$WORK"' EXIT

git -C "$ROOT" worktree add --detach "$WORK/base" "$BASE" >/dev/null
if [ -n "${BASE_BIN:-}" ]; then
  echo "== using $BASE_BIN for $BASE"
else
  echo "== building $BASE in $WORK/base"
  (cd "$WORK/base" && CARGO_TARGET_DIR="$WORK/target-base" cargo build --release --locked -p armsp -q) || {
    echo "building $BASE failed (commits before the pure-Rust default need CMake, a C++ compiler and libclang)" >&2
    exit 1
  }
fi
echo "== building this checkout"
(cd "$ROOT" && cargo build --release --locked -p armsp -q)
BIN_BASE="${BASE_BIN:-$WORK/target-base/release/armsp}"
BIN_NEW="$ROOT/target/release/armsp"

# Scenario 4 with re-planning off (the first plan alone), from the base's own scenario file so
# that both run the same world.
S4="$WORK/base/configs/orpp/scenario4.toml"
NEVER="$WORK/scenario4-never.toml"
sed 's/^replan = .*/replan = "never"/' "$S4" > "$NEVER"
grep -q '^replan = "never"' "$NEVER" || { echo "could not switch re-planning off in $S4" >&2; exit 1; }

median() { sort -g | awk '{v[NR]=$1} END {if (NR==0) {print "nan"} else if (NR%2) {print v[(NR+1)/2]} else {print (v[NR/2]+v[NR/2+1])/2}}'; }
field() { python3 -c "import json,sys; r=json.load(open(sys.argv[1]))[0]; print(r[sys.argv[2]])" "$1" "$2"; }
ratio() { python3 -c "import sys; a,b=float(sys.argv[1]),float(sys.argv[2]); print(f'{a/b:.2f}' if b>0 else 'nan')" "$1" "$2"; }

printf '\n%-44s %12s %12s %8s\n' "measure" "$BASE" "this" "ratio"
for alg in pso bbo de fa; do
  for which in base new; do
    bin=$BIN_BASE; [ "$which" = new ] && bin=$BIN_NEW
    : > "$WORK/first-$which" ; : > "$WORK/replan-$which" ; : > "$WORK/full-$which"
    for seed in $(seq 1 "$SEEDS"); do
      "$bin" orpp --config "$NEVER" --algorithm "$alg" --seed "$seed" --json > "$WORK/never.json"
      "$bin" orpp --config "$S4" --algorithm "$alg" --seed "$seed" --json > "$WORK/every.json"
      first=$(field "$WORK/never.json" cpu_s)
      echo "$first" >> "$WORK/first-$which"
      field "$WORK/every.json" cpu_s >> "$WORK/full-$which"
      python3 - "$WORK/every.json" "$first" >> "$WORK/replan-$which" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))[0]
n = r["replan_attempts"]
if n > 0:
    print((r["cpu_s"] - float(sys.argv[2])) / n)
EOF
    done
  done
  fb=$(median < "$WORK/first-base"); fn=$(median < "$WORK/first-new")
  rb=$(median < "$WORK/replan-base"); rn=$(median < "$WORK/replan-new")
  ub=$(median < "$WORK/full-base"); un=$(median < "$WORK/full-new")
  printf '%-44s %12.4f %12.4f %8s\n' "orpp s4 $alg first plan CPU s (median)" "$fb" "$fn" "$(ratio "$fb" "$fn")"
  printf '%-44s %12.4f %12.4f %8s\n' "orpp s4 $alg CPU s per re-plan (median)" "$rb" "$rn" "$(ratio "$rb" "$rn")"
  printf '%-44s %12.4f %12.4f %8s\n' "orpp s4 $alg full run CPU s (median)" "$ub" "$un" "$(ratio "$ub" "$un")"
done

for which in base new; do
  bin=$BIN_BASE; [ "$which" = new ] && bin=$BIN_NEW
  : > "$WORK/run-$which"
  for k in $(seq 1 "$REPEATS"); do
    rm -rf "$WORK/out-$which"
    t0=$(date +%s.%N)
    "$bin" run --out "$WORK/out-$which" > /dev/null
    t1=$(date +%s.%N)
    python3 -c "print($t1 - $t0)" >> "$WORK/run-$which"
  done
done
wb=$(median < "$WORK/run-base"); wn=$(median < "$WORK/run-new")
printf '%-44s %12.3f %12.3f %8s\n' "armsp run --out: wall s (median of $REPEATS)" "$wb" "$wn" "$(ratio "$wb" "$wn")"

MC="$WORK/base/configs/chapter5-montecarlo.toml"
for which in base new; do
  bin=$BIN_BASE; [ "$which" = new ] && bin=$BIN_NEW
  rm -rf "$WORK/mc-$which"
  TIMEFORMAT='%U %S'
  { time "$bin" montecarlo --runs "$MC_RUNS" --config "$MC" --tar pso --orpp de --out "$WORK/mc-$which" > /dev/null 2>&1; } 2> "$WORK/mc-time-$which"
  python3 - "$WORK/mc-time-$which" "$MC_RUNS" > "$WORK/mc-cpu-$which" <<'EOF'
import sys
u, s = open(sys.argv[1]).read().split()[-2:]
print((float(u) + float(s)) / int(sys.argv[2]))
EOF
  python3 - "$WORK/mc-$which/runs.csv" > "$WORK/mc-ok-$which" <<'EOF'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(sum(1 for r in rows if r.get("success", "").lower() == "true"), len(rows))
EOF
done
cb=$(cat "$WORK/mc-cpu-base"); cn=$(cat "$WORK/mc-cpu-new")
printf '%-44s %12.3f %12.3f %8s\n' "montecarlo: CPU s per mission ($MC_RUNS runs)" "$cb" "$cn" "$(ratio "$cb" "$cn")"
printf '%-44s %12s %12s\n' "montecarlo: successes" "$(cat "$WORK/mc-ok-base" | tr ' ' /)" "$(cat "$WORK/mc-ok-new" | tr ' ' /)"

for which in base new; do
  bin=$BIN_BASE; [ "$which" = new ] && bin=$BIN_NEW
  rm -rf "$WORK/mcall-$which"
  TIMEFORMAT='%U %S'
  { time "$bin" montecarlo --runs "$MC_ALL" --config "$MC" --out "$WORK/mcall-$which" > /dev/null 2>&1; } 2> "$WORK/mcall-time-$which"
done
python3 - "$WORK" "$MC_ALL" <<'EOF'
import csv, collections, sys
work, runs = sys.argv[1], int(sys.argv[2])
res = {}
for which in ("base", "new"):
    u, s = open(f"{work}/mcall-time-{which}").read().split()[-2:]
    rows = list(csv.DictReader(open(f"{work}/mcall-{which}/runs.csv")))
    per = collections.defaultdict(list)
    for r in rows:
        per[r["orpp"]].append(float(r["cpu_tar_s"]) + float(r["cpu_orpp_s"]))
    ok = sum(1 for r in rows if r.get("success", "").lower() == "true")
    res[which] = ((float(u) + float(s)) / len(rows), ok, len(rows), {k: sum(v) / len(v) for k, v in per.items()})
(cb, okb, nb, pb), (cn, okn, nn, pn) = res["base"], res["new"]
label = f"montecarlo, 16 pairs: CPU s per mission ({runs} worlds)"
print(f"{label:44s} {cb:12.3f} {cn:12.3f} {cb / cn:8.2f}")
print(f"{'montecarlo, 16 pairs: successes':44s} {str(okb) + '/' + str(nb):>12s} {str(okn) + '/' + str(nn):>12s}")
for k in ("pso", "bbo", "de", "fa"):
    if k in pb and k in pn:
        label = f"  planning CPU s per mission, ORPP {k}"
        print(f"{label:44s} {pb[k]:12.3f} {pn[k]:12.3f} {pb[k] / pn[k]:8.2f}")
EOF
