#!/usr/bin/env bash
# Builds EA4OP (op-solver, Kobeaga, Merino & Lozano; Apache-2.0) from a source directory and
# runs it beside `armsp tar` on OPLib instances, printing score and CPU side by side
# (scripts/peer_ea4op.py does the runs and the table).
#
#   scripts/peer_ea4op.sh OP_SOLVER_SRC [SEEDS] [INSTANCE...]
#
# OP_SOLVER_SRC is a checkout of github.com/gkobeaga/op-solver. Building it needs autoconf,
# automake, libtool, m4 and libgmp-dev (Debian: `apt install autoconf automake libtool m4
# libgmp-dev`); it is built in a temporary directory, the checkout is not touched. SEEDS
# defaults to 3. Without instances, the nine OPLib instances of
# crates/tar/tests/data/oplib/ run, with their published EA4OP scores; for the whole library
# pass the files of a checkout of github.com/bcamath-ds/OPLib (instances/gen*/…), and
# PUBLISHED=FILE.json for its published scores if you have them in the same form.
set -euo pipefail

SRC=${1:?usage: scripts/peer_ea4op.sh OP_SOLVER_SRC [SEEDS] [INSTANCE...]}
SEEDS=${2:-3}
shift $(( $# >= 2 ? 2 : 1 ))
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/armsp-ea4op.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

for tool in autoreconf automake libtoolize make cc; do
  command -v "$tool" >/dev/null || { echo "building op-solver needs $tool (Debian: apt install autoconf automake libtool m4 libgmp-dev)" >&2; exit 1; }
done
echo "== building op-solver from $SRC" >&2
cp -r "$SRC" "$WORK/op-solver"
(cd "$WORK/op-solver" && ./autogen.sh >"$WORK/build.log" 2>&1 && mkdir -p build && cd build \
  && ../configure >>"$WORK/build.log" 2>&1 && make -j"$(nproc)" >>"$WORK/build.log" 2>&1) || {
  echo "building op-solver failed; the log:" >&2; tail -20 "$WORK/build.log" >&2; exit 1; }
echo "== building armsp" >&2
(cd "$ROOT" && cargo build --release --locked -p armsp -q)

if [ $# -eq 0 ]; then
  set -- "$ROOT"/crates/tar/tests/data/oplib/*.oplib
  PUBLISHED=${PUBLISHED:-$ROOT/crates/tar/tests/data/oplib/ea4op_published.json}
fi
python3 "$ROOT/scripts/peer_ea4op.py" --solver "$WORK/op-solver/build/src/op-solver" \
  --armsp "$ROOT/target/release/armsp" --seeds "$SEEDS" ${PUBLISHED:+--published "$PUBLISHED"} "$@"
