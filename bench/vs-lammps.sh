#!/usr/bin/env bash
# The one-thread ratio to LAMMPS in interleaved rounds (issue 4; docs/performance.md, ninth
# session). run-bench.sh times LAMMPS's repeats first and shear-sim's after them, minutes apart;
# on this VM the speed of both drifts by 10-30 % between minutes, so one invocation's ratio moved
# by 0.1-0.3. Here every round runs LAMMPS and then each shear-sim binary on the same workload,
# back to back, and the ratio is taken per round (median and range over the rounds).
#
# Usage: bench/vs-lammps.sh WORKDIR SHEAR_SIM ...   (WORKDIR: a run-bench.sh work directory with
#        the packings poly-le<N>.ckpt and lammps/poly<N/1000>k.rst; make them once with run-bench.sh,
#        a 1e5 one with the anchor's scripts: docs/performance.md, thirteenth session)
#        A binary given as SHEAR_SIM@DIR resumes the packings of DIR instead (as in bench/ab.sh).
# Environment: NS ["5000 20000"], ROUNDS [5], PS [2e7] (particle-steps per run, as run-bench.sh),
#   AUTOGROUP_NICE (as in run-bench.sh; with setsid -w), LAMMPS_PREP [0]: 1 makes a missing
#   lammps/poly<N/1000>k.rst with the anchor's protocol (gen_packing.py at phi 0.45, seed 1 for
#   5000, 2 for 20000 as the anchor, 3 otherwise; in.prep to phi 0.658 and 50000 shear steps;
#   about 32 minutes of one core at 1e5).
# Output: per round and N the wall ns per particle-step of LAMMPS and of every binary and the
# ratio LAMMPS / shear-sim (> 1: shear-sim is faster), then the median and range per binary.
set -euo pipefail
if [ -n "${AUTOGROUP_NICE:-}" ]; then
  echo "$AUTOGROUP_NICE" >/proc/self/autogroup || { echo "vs-lammps: cannot set the autogroup nice" >&2; exit 1; }
fi
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
[ $# -ge 2 ] || { echo "usage: bench/vs-lammps.sh WORKDIR SHEAR_SIM ..." >&2; exit 2; }
[ -d "$1" ] || { echo "vs-lammps: WORKDIR $1 is not a directory (a run-bench.sh work directory)" >&2; exit 2; }
WORK=$(cd "$1" && pwd); shift
for b in "$@"; do
  [ -x "${b%%@*}" ] || { echo "vs-lammps: ${b%%@*} is not an executable shear-sim" >&2; exit 2; }
  [ "${b%%@*}" = "$b" ] || [ -d "${b#*@}" ] || { echo "vs-lammps: ${b#*@} (of $b) is not a directory" >&2; exit 2; }
done
NS=${NS:-"5000 20000"}
ROUNDS=${ROUNDS:-5}
PS=${PS:-2e7}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ANCHOR=${ANCHOR:-$HERE/../../shared/anchors/lammps}
[ -d "$ANCHOR" ] || ANCHOR=/work/shared/anchors/lammps
command -v lmp >/dev/null || { echo "vs-lammps: lmp not found (bench/run-bench.sh installs the lammps package)" >&2; exit 1; }
# The anchor's packing of N grains: poly5k, poly20k, poly100k, ... (N = 5000 -> 5k; a 1e5 packing is
# made with the anchor's gen_packing.py and in.prep as the others, see docs/performance.md,
# thirteenth session).
lmp_name() { awk -v n="$1" 'BEGIN {if (n % 1000 == 0) printf "poly%dk", n / 1000; else printf "poly%d", n}'; }
lmp_prep() {  # N -> $WORK/lammps/<name>.rst, the anchor's preparation (its run-bench.sh's, at any N)
  local n=$1 name seed=3; name=$(lmp_name "$1")
  [ "$n" = 5000 ] && seed=1; [ "$n" = 20000 ] && seed=2
  mkdir -p "$WORK/lammps"
  echo "vs-lammps: preparing $WORK/lammps/$name.rst (the anchor's in.prep; see prep_$name.log)" >&2
  (cd "$WORK/lammps" && python3 "$ANCHOR/gen_packing.py" poly "$n" 0.45 "$seed" "$name.data" >/dev/null &&
    lmp -in "$ANCHOR/in.prep" -var idir "$ANCHOR" -var variant poly -var data "$name.data" -var out "$name.rst" \
      -var phifast 0.55 -var phitarget 0.658 -var nshear 50000 -log "prep_$name.log" -screen none)
}
for n in $NS; do
  name=$(lmp_name "$n")
  [ -s "$WORK/lammps/$name.rst" ] || [ "${LAMMPS_PREP:-0}" != 1 ] || lmp_prep "$n"
  [ -s "$WORK/lammps/$name.rst" ] && [ -s "$WORK/poly-le$n.ckpt" ] ||
    { echo "vs-lammps: $WORK lacks lammps/$name.rst or poly-le$n.ckpt (run bench/run-bench.sh $WORK first; LAMMPS_PREP=1 makes the first)" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-5s %6s %10s" round N lammps
for b in "$@"; do printf " %10s %6s" "$(basename "$(dirname "$(dirname "${b%%@*}")")")" ratio; done
printf "\n"
for r in $(seq 1 "$ROUNDS"); do
  for n in $NS; do
    name=$(lmp_name "$n")
    steps=$(awk -v p="$PS" -v n="$n" 'BEGIN {s = int(p / n); if (s < 500) s = 500; print s}')
    (cd "$WORK/lammps" && lmp -in "$ANCHOR/in.bench" -var idir "$ANCHOR" -var variant poly -var rst "$name.rst" \
      -var neq 100 -var nrun "$steps" -var nthermo "$steps" -log "$tmp/l.log" -screen none)
    loop=$(grep '^Loop time' "$tmp/l.log" | tail -1 | awk '{print $4}')
    lns=$(awk -v n="$n" -v s="$steps" -v t="$loop" 'BEGIN {printf "%.2f", 1e9 * t / (n * s)}')
    printf "%-5s %6s %10s" "$r" "$n" "$lns"
    for b in "$@"; do
      w=$WORK
      [ "${b%%@*}" = "$b" ] || w=${b#*@}
      "${b%%@*}" --resume "$w/poly-le$n.ckpt" --any-version --threads 1 --quiet --tsv >/dev/null 2>"$tmp/o.err"
      ns=$(grep 'shear:' "$tmp/o.err" | sed -E 's/.* ([0-9.]+) ns\/particle-step.*/\1/')
      printf " %10s %6.2f" "$ns" "$(awk -v a="$lns" -v b="$ns" 'BEGIN {print a / b}')"
      echo "$n $b $(awk -v a="$lns" -v b="$ns" 'BEGIN {print a / b}')" >>"$tmp/ratios"
    done
    printf "\n"
  done
done
echo "# ratio LAMMPS / shear-sim (wall ns per particle-step of the same round): median [min, max]"
for n in $NS; do
  for b in "$@"; do
    awk -v n="$n" -v b="$b" '$1 == n && $2 == b {print $3}' "$tmp/ratios" | sort -g |
      awk -v n="$n" -v b="$b" '{a[NR] = $1} END {m = NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2;
        printf "# N = %s  %s: %.2f [%.2f, %.2f] over %d rounds\n", n, b, m, a[1], a[NR], NR}'
  done
done
echo "# load average: $(cut -d' ' -f1-3 /proc/loadavg); $(cat /proc/self/autogroup 2>/dev/null)"
