#!/usr/bin/env bash
# The two-thread speed-up against what the machine's two CPUs give at the same minute (issue 4;
# docs/performance.md, ninth session). On this VM the two vCPUs do not run at the same speed: a
# one-thread run pinned to CPU 1 took 53-70 ns per particle-step where CPU 0 took 47-48 in the same
# minutes (the host shares their cores with other work), and the ratio changes from minute to
# minute. A two-thread run can at best do the work of both CPUs at their own speeds, so every round
# runs, back to back: one thread pinned to CPU 0, one thread pinned to CPU 1, two threads
# (unpinned), and reports
#   speed-up     = t(1 thread, faster CPU) / t(2 threads)   (the issue's "x the one-thread throughput")
#   ceiling      = t(faster) / t_ideal, t_ideal = 1 / (1/t_0 + 1/t_1)   (both CPUs busy, perfect balance)
#   efficiency   = t_ideal / t(2 threads)
# Then the same two one-thread runs side by side, at the same time (CPU 0 and CPU 1, each its own
# copy of the run: what the machine gives two independent jobs, memory and caches shared), and
#   side ceiling = t(faster) / t_side, t_side = 1 / (1/t_0' + 1/t_1') of the side-by-side times,
# the speed-up two independent jobs would give (thirteenth session: 1.9-2.0 while the two-thread
# run gave 1.5); and the medians over the rounds. The two-thread run must end in the one-thread
# run's bits: the same state fingerprint (the summary's "state H", System::state_fingerprint) and
# the same TSV ("yes"); a binary without the fingerprint is compared by its TSV alone ("tsv").
#
# Each round also prints the one-way cache-line latency between CPU 0 and 1 (bench/core-latency,
# eleventh session: 185-211 ns in the VM's slow two-thread state).
#
# Usage: bench/threads.sh WORKDIR SHEAR_SIM   (WORKDIR: a run-bench.sh work directory with the packings
#        poly-le<N>.ckpt)
# Environment: NS ["20000"], ROUNDS [7], AUTOGROUP_NICE (as in run-bench.sh; with setsid -w).
set -euo pipefail
if [ -n "${AUTOGROUP_NICE:-}" ]; then
  echo "$AUTOGROUP_NICE" >/proc/self/autogroup || { echo "threads: cannot set the autogroup nice" >&2; exit 1; }
fi
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
[ $# -eq 2 ] || { echo "usage: bench/threads.sh WORKDIR SHEAR_SIM" >&2; exit 2; }
[ -d "$1" ] || { echo "threads: WORKDIR $1 is not a directory (a run-bench.sh work directory)" >&2; exit 2; }
WORK=$(cd "$1" && pwd)
SIM=$2
[ -x "$SIM" ] || { echo "threads: $SIM is not an executable shear-sim" >&2; exit 2; }
NS=${NS:-"20000"}
ROUNDS=${ROUNDS:-7}
command -v taskset >/dev/null || { echo "threads: taskset (util-linux) is required" >&2; exit 1; }
[ "$(nproc)" -ge 2 ] || { echo "threads: needs two CPUs" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {  # N threads [cpu [tag]] -> wall ns per particle-step; the TSV in $tmp/o<threads><tag>.tsv
  local pin=()
  [ -n "${3:-}" ] && pin=(taskset -c "$3")
  "${pin[@]}" "$SIM" --resume "$WORK/poly-le$1.ckpt" --any-version --threads "$2" --quiet --tsv >"$tmp/o$2${4:-}.tsv" 2>"$tmp/o${4:-}.err" || true
  grep -q 'shear:' "$tmp/o${4:-}.err" || {
    echo "threads: $SIM on $WORK/poly-le$1.ckpt ($2 threads) failed:" >&2; tail -3 "$tmp/o${4:-}.err" >&2; exit 1; }
  { grep -o '; state [0-9a-f]*' "$tmp/o${4:-}.err" || true; } >"$tmp/st$2${4:-}"
  grep 'shear:' "$tmp/o${4:-}.err" | sed -E 's/.* ([0-9.]+) ns\/particle-step.*/\1/'
}
side() {  # N -> the wall ns per particle-step of one-thread runs on CPU 0 and CPU 1 at the same time
  run "$1" 1 0 s0 >"$tmp/s0" & local p=$!
  run "$1" 1 1 s1 >"$tmp/s1"
  wait "$p"
  echo "$(cat "$tmp/s0") $(cat "$tmp/s1")"
}
# The one-way cache-line latency between CPU 0 and 1 in each round (bench/core-latency, next to the
# shear-sim binary or LATENCY=path; "-" when not built: cmake --build build --target core-latency).
LAT=${LATENCY:-$(dirname "$SIM")/core-latency}
lat() { if [ -x "$LAT" ]; then "$LAT" 0 1 | sed -E 's/.*latency ([0-9]+) ns.*/\1/'; else echo -; fi; }
printf "%-5s %6s %9s %9s %9s %9s %8s %11s %13s %12s %7s %s\n" round N "1thr cpu0" "1thr cpu1" "2thr" speed-up ceiling efficiency "side by side" "side ceiling" "lat ns" "2thr bits = 1thr"
for n in $NS; do
  [ -s "$WORK/poly-le$n.ckpt" ] || { echo "threads: $WORK/poly-le$n.ckpt missing (run bench/run-bench.sh $WORK first)" >&2; exit 2; }
  for r in $(seq 1 "$ROUNDS"); do
    a=$(run "$n" 1 0); b=$(run "$n" 1 1); c=$(run "$n" 2); read -r a2 b2 < <(side "$n"); l=$(lat)
    if ! cmp -s "$tmp/o1.tsv" "$tmp/o2.tsv" || ! cmp -s "$tmp/st1" "$tmp/st2"; then same=NO
    elif [ -s "$tmp/st1" ]; then same=yes
    else same=tsv; fi
    awk -v r="$r" -v n="$n" -v a="$a" -v b="$b" -v c="$c" -v a2="$a2" -v b2="$b2" -v s="$same" -v l="$l" 'BEGIN {
      f = a < b ? a : b; ti = 1 / (1 / a + 1 / b); ts = 1 / (1 / a2 + 1 / b2);
      printf "%-5s %6s %9.2f %9.2f %9.2f %9.2f %8.2f %11.2f %13s %12.2f %7s %s\n", r, n, a, b, c, f / c, f / ti, ti / c,
        sprintf("%.2f|%.2f", a2, b2), f / ts, l, s }' | tee -a "$tmp/rows"
  done
done
for n in $NS; do
  for col in 6 7 8 10; do
    awk -v n="$n" '$2 == n' "$tmp/rows" | awk -v c="$col" '{print $c}' | sort -g |
      awk -v n="$n" -v c="$col" 'BEGIN {nm[6] = "speed-up"; nm[7] = "ceiling"; nm[8] = "efficiency"; nm[10] = "side ceiling"}
        {a[NR] = $1} END {m = NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2;
        printf "# N = %s  %-12s median %.2f [%.2f, %.2f]\n", n, nm[c], m, a[1], a[NR]}'
  done
done
echo "# load average: $(cut -d' ' -f1-3 /proc/loadavg); $(cat /proc/self/autogroup 2>/dev/null)"
