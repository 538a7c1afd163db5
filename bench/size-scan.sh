#!/usr/bin/env bash
# Size scan of shear-sim's cost per particle-step (issue 4, docs/performance.md): for each N,
# the poly workload (D3, eta 1, d in [1, 10] cm) in a box widened as sqrt(N/5000) from 5 d_max
# (same column height for every N), fresh from the dilute initial column, PS/N steps of the
# compaction phase on one thread. CPU time of the run minus that of the same run stopped after
# its first step (setup); median of REPS. Several binaries are compared in one invocation,
# interleaved (the first column names the binary).
#
# Usage: bench/size-scan.sh SHEAR_SIM [SHEAR_SIM ...]
# Environment: NS ["1000 5000 20000 100000"], PS [2e7], REPS [3], WORK [build/bench/scan],
#   GSD_GEN [the gsd-gen next to the first binary].
set -euo pipefail
NS=${NS:-"1000 5000 20000 100000"}
PS=${PS:-2e7}
REPS=${REPS:-3}
WORK=${WORK:-build/bench/scan}
[ $# -ge 1 ] || { echo "usage: bench/size-scan.sh SHEAR_SIM [SHEAR_SIM ...]" >&2; exit 2; }
GSD_GEN=${GSD_GEN:-$(dirname "$1")/gsd-gen}
mkdir -p "$WORK"
TIMEFORMAT="CPU %3U %3S"
median() { sort -g | awk '{a[NR]=$1} END {if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
printf "%-40s %7s %6s %9s %11s %9s\n" binary N steps "cpu_s" "p-steps/s" "ns/p-step"
for n in $NS; do
  d=$WORK/d$n.tsv
  [ -s "$d" ] || "$GSD_GEN" --dist D3 --eta 1 --dmin 0.01 --dmax 0.1 -n "$n" --seed 1 -o "$d"
  box=$(awk -v n="$n" 'BEGIN {f = n > 5000 ? sqrt(n / 5000) : 1; printf "%.6g", 0.5 * f}')
  steps=$(awk -v p="$PS" -v n="$n" 'BEGIN {s = int(p / n); if (s < 20) s = 20; print s}')
  run() {  # binary steps -> CPU seconds
    { time "$1" --diameters "$d" --density 2500 --kn 5e5 --en 0.5 --mu 0.3 --dt-frac 0.069 --pressure 1000 \
      --rate 0.2472 --steps 100 --seed 1 --quiet --lx "$box" --ly "$box" --stop-after-steps "$2" \
      >/dev/null 2>/dev/null || true; } 2>&1 | awk '/^CPU/ {print $2 + $3}'
  }
  declare -A C0 CS
  for b in "$@"; do C0[$b]=$(run "$b" 1); CS[$b]=""; done
  for r in $(seq 1 "$REPS"); do for b in "$@"; do CS[$b]+="$(run "$b" $((steps + 1))) "; done; done
  for b in "$@"; do
    c=$(tr ' ' '\n' <<<"${CS[$b]}" | grep . | median)
    awk -v b="$b" -v n="$n" -v s="$steps" -v c="$c" -v c0="${C0[$b]}" \
      'BEGIN {v = n * s / (c - c0); printf "%-40s %7d %6d %9.3f %11.4g %9.1f\n", b, n, s, c - c0, v, 1e9 / v}'
  done
done
echo "# load average: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
