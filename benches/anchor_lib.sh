# Shared by the *_vs_anchor.sh scripts (sourced, not run): builds the C performance anchor's
# benchmark of one model from ../shared/perf-anchor (or $KANE_PERF_ANCHOR) as its run.sh does,
# and times it over its 64 states, pinned to one core.

anchor=${KANE_PERF_ANCHOR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/../shared/perf-anchor}
[ -d "$anchor/src" ] || { echo "no C anchor at $anchor (set KANE_PERF_ANCHOR)" >&2; exit 2; }
anchor_build=$(mktemp -d)
trap 'rm -rf "$anchor_build"' EXIT
pin=""
command -v taskset >/dev/null && [ "$(nproc)" -gt 1 ] && pin="taskset -c 1"

# anchor_compile MODEL: the anchor's bench binary of MODEL (rigid_body, two_body).
anchor_compile() {
    local m=$1
    gcc -O3 -march=native -w -I"$anchor/src" -c "$anchor/src/kane_$m.c" -o "$anchor_build/kane_$m.o"
    gcc -O3 -march=native -w -I"$anchor/src" -DDIMS_H="\"dims_$m.h\"" \
        -DBENCH_INC="\"bench_$m.inc\"" "$anchor/src/bench.c" "$anchor_build/kane_$m.o" -lm \
        -o "$anchor_build/bench_$m"
}

# anchor_ns MODEL EVALS: the median ns of the anchor's rhs over three runs of EVALS evaluations.
anchor_ns() {
    BENCH_ONLY="cse/rhs_symLU" $pin "$anchor_build/bench_$1" "$anchor/states/states_$1.bin" "$2" 3 |
        sed -n 's/.*"what": "rhs_symLU".*"median_ns": \([0-9.]*\).*/\1/p'
}

# quartiles: the lower quartile, median and upper quartile of the numbers on standard input.
quartiles() {
    sort -n | awk '{ a[NR] = $1 } END {
        printf "lower quartile %.3f, median %.3f, upper quartile %.3f (%d rounds)\n",
            a[int((NR + 3) / 4)], a[int((NR + 1) / 2)], a[int((3 * NR + 3) / 4)], NR }'
}
