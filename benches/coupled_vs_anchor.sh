#!/usr/bin/env bash
# One right-hand-side evaluation inside the whole coupled speed case against the C anchor's
# bare two_body right-hand side, measured alternately so that the machine's minute-to-minute
# speed (up to 50% here) cancels in each ratio (README, Speed).
#
#   benches/coupled_vs_anchor.sh [ROUNDS [REVOLUTIONS]]     (defaults 15 and 0.02)
#
# Each round times the anchor's two_body rhs (its bench.c over its 64 states, median of three
# runs of 300 000 evaluations) and then the speed case for REVOLUTIONS through the runtime's
# API (models/examples/coupled_speed.rs: wall time per evaluation, the halo correction not
# included), both pinned to one core; prints the quartiles of the per-round ratios.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
anchor=${KANE_PERF_ANCHOR:-$here/../shared/perf-anchor}
rounds=${1:-15}
rev=${2:-0.02}
[ -d "$anchor/src" ] || { echo "no C anchor at $anchor (set KANE_PERF_ANCHOR)" >&2; exit 2; }
build=$(mktemp -d)
trap 'rm -rf "$build"' EXIT
gcc -O3 -march=native -w -I"$anchor/src" -c "$anchor/src/kane_two_body.c" -o "$build/kane.o"
gcc -O3 -march=native -w -I"$anchor/src" -DDIMS_H='"dims_two_body.h"' \
    -DBENCH_INC='"bench_two_body.inc"' "$anchor/src/bench.c" "$build/kane.o" -lm -o "$build/bench"
(cd "$here" && cargo build --release -q -p kane-models --example coupled_speed)
speed="$here/target/release/examples/coupled_speed"
pin=""
command -v taskset >/dev/null && [ "$(nproc)" -gt 1 ] && pin="taskset -c 1"
ratios=()
for r in $(seq "$rounds"); do
    c=$(BENCH_ONLY="cse/rhs_symLU" $pin "$build/bench" "$anchor/states/states_two_body.bin" 300000 3 |
        sed -n 's/.*"what": "rhs_symLU".*"median_ns": \([0-9.]*\).*/\1/p')
    k=$($pin "$speed" "$rev" | sed -n '1s/.*s, \([0-9.]*\) ns\/evaluation/\1/p')
    ratio=$(awk -v k="$k" -v c="$c" 'BEGIN { printf "%.3f", k / c }')
    echo "round $r: coupled $k ns, C anchor $c ns, ratio $ratio"
    ratios+=("$ratio")
done
printf '%s\n' "${ratios[@]}" | sort -n | awk '{ a[NR] = $1 } END {
    printf "ratio over %d rounds: lower quartile %.3f, median %.3f, upper quartile %.3f\n",
        NR, a[int((NR + 3) / 4)], a[int((NR + 1) / 2)], a[int((3 * NR + 3) / 4)] }'
