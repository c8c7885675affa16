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
source "$here/benches/anchor_lib.sh"
rounds=${1:-15}
rev=${2:-0.02}
anchor_compile two_body
(cd "$here" && cargo build --release -q -p kane-models --example coupled_speed)
speed="$here/target/release/examples/coupled_speed"
for r in $(seq "$rounds"); do
    c=$(anchor_ns two_body 300000)
    k=$($pin "$speed" "$rev" | sed -n '1s/.*s, \([0-9.]*\) ns\/evaluation/\1/p')
    ratio=$(awk -v k="$k" -v c="$c" 'BEGIN { printf "%.3f", k / c }')
    echo "round $r: coupled $k ns, C anchor $c ns, ratio $ratio" >&2
    echo "$ratio"
done | quartiles | sed 's/^/coupled per evaluation \/ C anchor rhs: /'
