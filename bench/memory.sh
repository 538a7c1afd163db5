#!/usr/bin/env bash
# Memory per grain of shear-sim on the cached benchmark packings (issue 4's target: at most 1 KiB
# per particle, neighbour lists and contact history included; docs/performance.md).
#
# For every workload, thread count and N it runs `shear-sim --resume WORK/<workload><N>.ckpt
# --quiet --tsv` REPS times (as run-bench.sh times them) and takes the median peak resident set
# (/usr/bin/time's %M, KiB). It prints two figures per grain:
#   - over_help: (peak - peak of `shear-sim --help`) / N. Conservative: it also counts the fixed
#     memory of any run that --help does not touch (code pages of the binary and its libraries,
#     the library heaps made at start-up; ~1 MiB here), which is a larger share of small runs.
#   - marginal: (peak - peak at BASE_N) / (N - BASE_N), the memory that grows with the grains,
#     BASE_N the smallest N of NS (the same workload, resumed the same way).
#
# Usage: bench/memory.sh WORKDIR [SHEAR_SIM]
#   WORKDIR holds the packings run-bench.sh prepares (e.g. `BIN=build/bin WORKLOADS="poly-le
#   mono-le" LAMMPS=0 NS="1000 5000 20000" THREADS=1 REPS=1 bench/run-bench.sh WORKDIR`).
# Environment: WORKLOADS ["poly-le mono-le"], NS ["1000 5000 20000"], THREADS ["1 2"], REPS [5].
set -euo pipefail

usage() { sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; }
case "${1:-}" in
  -h | --help) usage; exit 0 ;;
  "") usage >&2; exit 2 ;;
esac
WORK=$1
SIM=${2:-build/bin/shear-sim}
WORKLOADS=${WORKLOADS:-poly-le mono-le}
NS=${NS:-1000 5000 20000}
THREADS=${THREADS:-1 2}
REPS=${REPS:-5}
TIME=/usr/bin/time
[ -x "$TIME" ] || { echo "memory: /usr/bin/time is required (apt-get install time)" >&2; exit 2; }
[ -x "$SIM" ] || { echo "memory: no shear-sim at $SIM" >&2; exit 2; }
[ -d "$WORK" ] || { echo "memory: no work directory $WORK" >&2; exit 2; }
[[ "$REPS" =~ ^[1-9][0-9]*$ ]] || { echo "memory: REPS must be a positive integer, got '$REPS'" >&2; exit 2; }

median() { sort -n | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
peak() {  # peak RSS (KiB) of the command, median of REPS runs
  for _ in $(seq "$REPS"); do
    "$TIME" -f "RSS %M" "$@" 2>&1 >/dev/null | awk '/^RSS/ {print $2}'
  done | median
}

help_kib=$(peak "$SIM" --help)
base_n=$(printf '%s\n' $NS | sort -n | head -1)
echo "# $SIM; peak RSS of --help: $help_kib KiB; marginal: against N = $base_n; median of $REPS runs"
printf "%-8s %8s %3s %10s %10s %10s\n" workload N thr peak_KiB over_help marginal
for w in $WORKLOADS; do
  for t in $THREADS; do
    base=""
    for n in $(printf '%s\n' $NS | sort -n); do
      ckpt=$WORK/$w$n.ckpt
      [ -f "$ckpt" ] || { echo "memory: no packing $ckpt (skipped)" >&2; continue; }
      kib=$(peak "$SIM" --resume "$ckpt" --any-version --threads "$t" --quiet --tsv)
      [ "$n" = "$base_n" ] && base=$kib
      awk -v w="$w" -v n="$n" -v t="$t" -v k="$kib" -v h="$help_kib" -v b="$base" -v bn="$base_n" 'BEGIN {
        m = (b != "" && n != bn) ? sprintf("%.3f", (k - b) / (n - bn)) : "-"
        printf "%-8s %8d %3d %10d %10.3f %10s\n", w, n, t, k, (k - h) / n, m }'
    done
  done
done
