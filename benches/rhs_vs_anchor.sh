#!/usr/bin/env bash
# kane's right-hand sides against the C anchor's over the anchor's own 64 states, measured
# alternately so that the machine's minute-to-minute speed cancels in each ratio (README,
# Performance).
#
#   benches/rhs_vs_anchor.sh [ROUNDS]     (default 5)
#
# Each round, for rigid_body and then two_body: the anchor's rhs (median of three runs of its
# bench.c), then kane's `derivatives` and `derivatives_prepared` (criterion, benches/anchor.rs,
# its median estimate) and, for rigid_body on x86-64 with AVX2, the hand-vectorised bound
# (benches/anchor/hand_simd.rs) over padded records and the same behind kane's `SVector`
# interface (returned by value, and stored into one 13-value array), all pinned to one core;
# prints the quartiles of the per-round ratios.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
source "$here/benches/anchor_lib.sh"
rounds=${1:-5}
anchor_compile rigid_body
anchor_compile two_body
bench=$(cd "$here" && cargo bench -p kane-benches --bench anchor --no-run 2>&1 |
    sed -n 's/.*Executable.*(\(.*\)).*/\1/p')
[ -n "$bench" ] && [ -f "$here/$bench" ] || { echo "could not build the anchor benchmark" >&2; exit 1; }
ratios=$(mktemp)
trap 'rm -rf "$anchor_build" "$ratios"' EXIT
for r in $(seq "$rounds"); do
    for m in rigid_body two_body; do
        c=$(anchor_ns "$m" 1000000)
        times=$($pin "$here/$bench" --bench "${m}_rhs" --warm-up-time 1 --measurement-time 3 \
            2>/dev/null | sed -n 's/.*time: *\[[0-9.]* [a-z]* \([0-9.]*\) ns.*/\1/p' | tr '\n' ' ')
        read -r plain prepared prepared_into hand by_value into _ <<<"$times"
        echo "round $r $m: C anchor $c ns, derivatives $plain ns, prepared $prepared ns, prepared into $prepared_into ns${hand:+, hand-vectorised $hand ns}${by_value:+, by value $by_value ns}${into:+, into $into ns}" >&2
        awk -v m="$m" -v c="$c" -v a="$plain" -v b="$prepared" -v p="$prepared_into" -v h="${hand:-}" -v v="${by_value:-}" -v n="${into:-}" 'BEGIN {
            printf "%s plain %.3f\n%s prepared %.3f\n%s prepared-into %.3f\n", m, a / c, m, b / c, m, p / c
            if (h != "") printf "%s hand-vectorised %.3f\n", m, h / c
            if (v != "") printf "%s hand-vectorised-by-value %.3f\n", m, v / c
            if (n != "") printf "%s hand-vectorised-into %.3f\n", m, n / c }' >>"$ratios"
    done
done
for m in rigid_body two_body; do
    for kind in plain prepared prepared-into hand-vectorised hand-vectorised-by-value hand-vectorised-into; do
        grep -q "^$m $kind " "$ratios" || continue
        printf '%s %s / C anchor: ' "$m" "$kind"
        awk -v m="$m" -v k="$kind" '$1 == m && $2 == k { print $3 }' "$ratios" | quartiles
    done
done
