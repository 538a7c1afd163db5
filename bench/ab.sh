#!/usr/bin/env bash
# Interleaved before/after rounds on cached packings (docs/performance.md): for every round, every
# N, every binary and every thread count, one `shear-sim --resume WORK/poly-le<N>.ckpt` run; prints
# the wall ns per particle-step and the time split of the shear summary line, and the state
# fingerprint of the summary ("state H", System::state_fingerprint: equal = the same bits; for a
# binary without it, "tsv:" and the md5 of the TSV series, which hides last-bit differences). At
# the end, per N and thread count, every binary's median and quartiles over the rounds and, for every binary after the first, the
# median and quartiles of its ratio to the first binary in the same round (with 3 rounds the
# quartiles are the extremes).
#
# Usage: bench/ab.sh SHEAR_SIM_A SHEAR_SIM_B ...      (the binaries to compare)
#   A binary given as SHEAR_SIM@DIR resumes the packings of DIR instead of WORK (for builds whose
#   checkpoint layouts differ: each resumes packings prepared by itself the same way).
# Environment: WORK [build/bench], NS ["5000 20000"], THREADS ["1"], ROUNDS [3],
#   WORKLOAD [poly-le], AUTOGROUP_NICE (as in run-bench.sh; with setsid -w).
set -euo pipefail
if [ -n "${AUTOGROUP_NICE:-}" ]; then
  echo "$AUTOGROUP_NICE" >/proc/self/autogroup || { echo "ab: cannot set the autogroup nice" >&2; exit 1; }
fi
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
WORK=${WORK:-build/bench}
NS=${NS:-"5000 20000"}
THREADS=${THREADS:-1}
ROUNDS=${ROUNDS:-3}
WORKLOAD=${WORKLOAD:-poly-le}
[ $# -ge 1 ] || { echo "usage: bench/ab.sh SHEAR_SIM ..." >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-5s %6s %3s %-28s %9s %8s %-32s %s\n" round N thr binary "ns/p-step" rebuilds "state (bits)" "split % (neighbour pairs walls integrate)"
k=0  # (the binary's position in the arguments)
for r in $(seq 1 "$ROUNDS"); do
  for n in $NS; do
    for t in $THREADS; do
      for arg in "$@"; do
        b=${arg%%@*} w=$WORK
        [ "$b" = "$arg" ] || w=${arg#*@}
        "$b" --resume "$w/$WORKLOAD$n.ckpt" --any-version --threads "$t" --quiet --tsv >"$tmp/o.tsv" 2>"$tmp/o.err" || true
        l=$(grep 'shear:' "$tmp/o.err") || {
          echo "ab: $b on $w/$WORKLOAD$n.ckpt ($t threads) failed:" >&2; tail -3 "$tmp/o.err" >&2; exit 1; }
        ns=$(sed -E 's/.* ([0-9.]+) ns\/particle-step.*/\1/' <<<"$l")
        rb=$(sed -E 's/.* ([0-9]+) rebuilds, .*/\1/' <<<"$l")
        sp=$(sed -E 's/.*split %: neighbour ([0-9.-]+) pairs ([0-9.-]+) walls ([0-9.-]+) integrate ([0-9.-]+).*/\1 \2 \3 \4/' <<<"$l")
        st=$(grep -o '; state [0-9a-f]*' <<<"$l" | cut -d' ' -f3 || true)
        [ -n "$st" ] || st="tsv:$(md5sum <"$tmp/o.tsv" | cut -c1-28)"
        printf "%-5s %6s %3s %-28s %9s %8s %-32s %s\n" "$r" "$n" "$t" "$(basename "$(dirname "$b")")/$(basename "$b")" "$ns" "$rb" "$st" "$sp"
        printf "%s %s %s %s %s\n" "$r" "$n" "$t" "$k" "$ns" >>"$tmp/rows"
        k=$((k + 1))
      done
      k=0
    done
  done
done
# Per N and thread count: the median ns per particle-step of every binary, and of every binary
# after the first its ratio to the first one in the same round (paired: the machine's speed
# changes between rounds more than most effects; sixteenth session), median [first, third
# quartile] over the rounds (the quartiles: the values ranked (n - 1) / 4 from either end).
quartiles() {  # values on stdin -> "median [q1, q3]"
  sort -g | awk '{v[NR] = $1} END {
    n = NR
    m = (n % 2) ? v[(n + 1) / 2] : (v[n / 2] + v[n / 2 + 1]) / 2
    lo = v[int((n - 1) / 4) + 1]; hi = v[n - int((n - 1) / 4)]
    printf "%.3f [%.3f, %.3f]", m, lo, hi }'
}
for n in $NS; do
  for t in $THREADS; do
    for ((k = 0; k < $#; k++)); do
      b=${@:k+1:1}; b=${b%%@*}
      med=$(awk -v n="$n" -v t="$t" -v k="$k" '$2 == n && $3 == t && $4 == k {print $5}' "$tmp/rows" | quartiles)
      line="# N = $n  threads $t  $(basename "$(dirname "$b")")/$(basename "$b"): ns/p-step $med"
      if [ "$k" -gt 0 ]; then
        ratio=$(awk -v n="$n" -v t="$t" -v k="$k" '$2 == n && $3 == t && $4 == 0 {a[$1] = $5}
          $2 == n && $3 == t && $4 == k {b[$1] = $5} END {for (r in b) if (r in a) print b[r] / a[r]}' "$tmp/rows" | quartiles)
        line="$line; / the first binary, paired by round: $ratio"
      fi
      echo "$line"
    done
  done
done
echo "# load average: $(cut -d' ' -f1-3 /proc/loadavg); $(cat /proc/self/autogroup 2>/dev/null)"
