#!/usr/bin/env bash
# Benchmark of shear-sim against LAMMPS (issue 4; docs/performance.md).
#
# shear-sim: fixed-length shear runs on compacted packings (compacted once per workload and N with
# --save-compacted and cached in WORKDIR; every timed run resumes that checkpoint), timed over the
# shear phase. LAMMPS (/usr/bin/lmp, Debian package lammps): the anchor's inputs
# (../shared/anchors/lammps: gran/hooke/history, Lees-Edwards box at constant volume), its
# packings prepared once with the anchor's in.prep and cached in WORKDIR/lammps, timed over a short
# run of the same number of particle-steps. One table, with the ratio to LAMMPS.
#
# Usage: bench/run-bench.sh [WORKDIR]                      (default WORKDIR: build/bench)
# Environment (defaults in brackets):
#   BIN        directory of the tools (a Release build)                      [build/bin]
#   NS         particle numbers                                              ["5000 20000"]
#   WORKLOADS  poly-le, mono-le: the LAMMPS anchor's workload (the headline ratio): shear-sim
#              --scene le, the periodic Lees-Edwards cube at LAMMPS's constant solid fraction
#              (0.658 poly, 0.600 mono), compressed from the random placement in 20000 steps
#              (--compress-steps), then sheared to LAMMPS's strain before its restart (50000
#              steps poly, 20000 mono) and cached; the timed runs continue that shear.
#              poly, mono, poly-mu0: the sawtooth cell at P = 1000 Pa (D3 eta 1 on [1, 10] cm,
#              d = 5 cm; poly-mu0 = poly with mu_p = 0, the frictionless compile-time law)
#                                                         ["poly-le mono-le poly mono poly-mu0"]
#   THREADS    thread counts                                                 ["1 2"]
#   REPS       repeats per configuration (median reported)                   [3]
#   PS         particle-steps per timed run (steps = PS / N)                 [2e7]
#   STEPS      if set: the timed window in steps at every N instead of PS / N, written into the
#              packings it prepares (a cached packing keeps its own); the dense size scan below:
#              the same window, hence about the same number of rebuilds, at every N [""]
#   LAMMPS     1: also run LAMMPS (installs the Debian package when missing, needs root) [1]
#   PREP       1: compact missing packings (minutes per packing: about 2 CPU minutes for 5000
#              poly grains, 4x that for 20000); 0: skip rows without one     [1]
#   LE_COMPRESS, LE_SHEAR  poly-le/mono-le preparation: compression steps [20000] and shear
#              steps before the checkpoint [50000 poly, 20000 mono]
#   PREP_THREADS  threads of the preparations (the packing does not depend on it)       [2]
#   LE_STAGES  poly-le/mono-le preparation: shear-sim --compress-stages (0: one linear ramp, the
#              packings of the tables before the seventh session; N: the LAMMPS anchor's staged,
#              quasi-static compression in N steps of solid fraction with holds) [0]. The dense
#              size scan needs it: the linear ramp in 20000 steps ends at phi 0.658 with
#              sigma_zz ~ 190 kPa (10x the sheared state) and at 1e5 grains its largest overlap
#              reaches 0.5 of the smaller radius (docs/performance.md, seventh session); e.g.
#              the dense size scan of docs/performance.md (twenty-first session), in its own WORKDIR:
#              WORKLOADS=poly-le LAMMPS=0 LE_COMPRESS=30000 LE_STAGES=6 LE_SHEAR=5000 STEPS=1000
#              NS="1000 5000 20000 100000 200000 400000 1000000" (1e6: ~45-50 min of preparation on two
#              threads, ~1 GB)
#   SCAN       particle numbers of the size scan (compaction phase, see below) [""]
#   AUTOGROUP_NICE  if set, written to /proc/self/autogroup first (Linux with
#              sched_autogroup_enabled: nice values count only inside one session's autogroup,
#              so a nice-19 job of another session takes a core's half from this benchmark;
#              e.g. AUTOGROUP_NICE=-19 setsid -w bench/run-bench.sh gives the benchmark the CPU
#              the way nice was meant to, and setsid keeps the change to the benchmark's own
#              group) [""]
#
# Throughput columns: "p-steps/s wall" is particle-steps per second of wall-clock time (the
# shear-sim summary line; LAMMPS's loop time); "p-steps/s cpu" divides by the CPU time of the
# timed part instead (shear-sim: user+sys of the run minus that of the same run stopped after
# its first step; LAMMPS: loop time x its "% CPU use"). On a loaded machine the CPU column is the
# fair one-thread comparison; thread speed-ups need the wall column on an idle machine.
# The ratio column is shear-sim / LAMMPS (1 MPI rank, neighbor bin) of the cpu column.
#
# Parameters of shear-sim follow the LAMMPS anchor: density 2500, kn = 5e5 N/m, en = 0.5,
# kt/kn = 2/7, mu = 0.3, dt = pi sqrt(m_min/kn)/20 (--dt-frac 0.069 of shear-sim's smallest-pair
# contact time), skin 0.1 d_min, rate from I = 1e-2 at the number-mean diameter (poly 0.2472 1/s,
# mono 0.1265 1/s); the cell rows at P = 1000 Pa. Diameters: gsd-gen's D3 with eta 1 on
# [0.01, 0.1] m, i.e. the anchor's law (number pdf ~ d^-2, d = d_min/(1-u) rejected above d_max)
# drawn with shear-sim's own generator (same law, not the same numbers). One difference remains
# in the contact law: shear-sim's damping gives e_n = 0.5 for every pair, LAMMPS's gran/hooke one
# mass-specific gamma_n (e_n = 0.5 only for two 5 cm grains).
# Also checks that every thread count ends in the one-thread run's bits: the same TSV series and
# the same state fingerprint (the summary's "state H", System::state_fingerprint).
#
# Size scan (SCAN="1000 5000 20000 100000"): fresh runs from the dilute initial column, stopped after
# PS/N steps of the compaction phase (no compacted packing needed), poly workload, one thread, box
# widened as sqrt(N/5000) above 5000 grains (same column height); CPU throughput and peak RSS per N
# (cost and memory slope per particle). bench/size-scan.sh runs the same scan for several
# binaries interleaved (before/after comparisons).
set -euo pipefail
if [ -n "${AUTOGROUP_NICE:-}" ]; then
  echo "$AUTOGROUP_NICE" >/proc/self/autogroup || { echo "run-bench: cannot set the autogroup nice" >&2; exit 1; }
fi
BIN=${BIN:-build/bin}
# OpenMP runs only the neighbour build and the initial evaluation (the step has its own team of
# threads that spins briefly, then sleeps); libgomp's default spinning is ruinous on a shared machine.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
NS=${NS:-"5000 20000"}
WORKLOADS=${WORKLOADS:-"poly-le mono-le poly mono poly-mu0"}
THREADS=${THREADS:-"1 2"}
REPS=${REPS:-3}
PS=${PS:-2e7}
STEPS=${STEPS:-""}
PREP_THREADS=${PREP_THREADS:-2}
LAMMPS=${LAMMPS:-1}
PREP=${PREP:-1}
SCAN=${SCAN:-""}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ANCHOR=${ANCHOR:-$HERE/../../shared/anchors/lammps}
[ -d "$ANCHOR" ] || ANCHOR=/work/shared/anchors/lammps
WORK=${1:-build/bench}
mkdir -p "$WORK"
WORK=$(cd "$WORK" && pwd)
BIN=$(cd "$BIN" && pwd)
TIME=/usr/bin/time
[ -x "$TIME" ] || { echo "run-bench: /usr/bin/time is required (apt-get install time)" >&2; exit 1; }
ANYV=""
"$BIN/shear-sim" --help | grep -q -- --any-version && ANYV=--any-version

median() { sort -g | awk '{a[NR]=$1} END {if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
cpu_of() { awk '/^CPU/ {print $2 + $3}' "$1"; }  # user+sys seconds from a "CPU user sys" line
TIMEFORMAT="CPU %3U %3S"  # bash's time: CPU seconds of the command and its children, in ms

gen_args() {  # workload -> gsd-gen arguments, rate, mu, LE solid fraction, LE shear steps of the prep
  case $1 in
    poly) echo "--dist D3 --eta 1 --dmin 0.01 --dmax 0.1|0.2472|0.3||" ;;
    poly-mu0) echo "--dist D3 --eta 1 --dmin 0.01 --dmax 0.1|0.2472|0||" ;;
    mono) echo "--dist mono --diameter 0.05|0.1265|0.3||" ;;
    poly-le) echo "--dist D3 --eta 1 --dmin 0.01 --dmax 0.1|0.2472|0.3|0.658|50000" ;;
    mono-le) echo "--dist mono --diameter 0.05|0.1265|0.3|0.600|20000" ;;
  esac
}
base_of() { local b=${1%-mu0}; echo "${b%-le}"; }  # workload -> LAMMPS variant (poly, mono)

# --- LAMMPS -----------------------------------------------------------------------------------
declare -A LMP_CPU LMP_WALL LMP_NB LMP_Z
lammps_case() {  # workload N -> anchor case name ("" when the anchor has none)
  case "$1:$2" in poly:5000) echo poly5k ;; poly:20000) echo poly20k ;; mono:5000) echo mono5k ;;
    mono:20000) echo mono20k ;; *) echo "" ;; esac
}
run_lammps() {  # workload N
  local name; name=$(lammps_case "$1" "$2"); [ -n "$name" ] || return 0
  local L=$WORK/lammps; mkdir -p "$L"
  if [ ! -s "$L/$name.rst" ]; then
    [ "$PREP" = 1 ] || return 0
    (cd "$L" && STAGES="gen prep" CASES_SEL="$name" bash "$ANCHOR/run-bench.sh" . >"$L/prep_$name.out" 2>&1) || return 0
  fi
  local variant=${1%-mu0} steps; steps=$(awk -v p="$PS" -v n="$2" 'BEGIN {s = int(p / n); if (s < 500) s = 500; print s}')
  local cpus=() walls=()
  for r in $(seq 1 "$REPS"); do
    (cd "$L" && lmp -in "$ANCHOR/in.bench" -var idir "$ANCHOR" -var variant "$variant" -var rst "$name.rst" \
      -var neq 100 -var nrun "$steps" -var nthermo "$steps" -log "bench_$name.r$r.log" -screen none)
    local lg=$L/bench_$name.r$r.log
    local loop; loop=$(grep '^Loop time' "$lg" | tail -1 | awk '{print $4}')
    local pc; pc=$(grep 'CPU use' "$lg" | tail -1 | sed -E 's/^([0-9.]+)% CPU use.*/\1/')
    walls+=("$(awk -v n="$2" -v s="$steps" -v t="$loop" 'BEGIN {print n * s / t}')")
    cpus+=("$(awk -v n="$2" -v s="$steps" -v t="$loop" -v c="$pc" 'BEGIN {print n * s / (t * c / 100)}')")
    LMP_NB[$1$2]=$(grep 'Ave neighs/atom' "$lg" | tail -1 | awk '{printf "%.3g", 2 * $4}')
    LMP_Z[$1$2]=$(grep '^BENCH_END' "$lg" | tail -1 | sed -E 's/.* Z=([0-9.e+-]+).*/\1/' | awk '{printf "%.3g", $1}')
  done
  LMP_WALL[$1$2]=$(printf "%s\n" "${walls[@]}" | median)
  LMP_CPU[$1$2]=$(printf "%s\n" "${cpus[@]}" | median)
  printf "%-8s %6s %3s %6s %11.4g %11.4g %9.1f %7s %7s %8s %6s %5s %s\n" lammps "$2" 1 "$steps" "${LMP_WALL[$1$2]}" \
    "${LMP_CPU[$1$2]}" "$(awk -v m="${LMP_CPU[$1$2]}" 'BEGIN {print 1e9 / m}')" "${LMP_NB[$1$2]}" "${LMP_Z[$1$2]:--}" - 1 - "(LAMMPS $name, bin)"
}
if [ "$LAMMPS" = 1 ] && ! command -v lmp >/dev/null; then
  { apt-get install -y lammps >/dev/null 2>&1 || { apt-get update >/dev/null && apt-get install -y lammps >/dev/null; }; } ||
    { echo "run-bench: LAMMPS missing and not installable; LAMMPS=0 to skip" >&2; exit 1; }
fi

printf "%-8s %6s %3s %6s %11s %11s %9s %7s %7s %8s %6s %5s %s\n" workload N thr steps "p-steps/s" "p-steps/s" "ns/p-step" "neigh/p" "cont/p" "RSS_KiB" "ratio" "x1thr" "split % of the shear phase"
printf "%-8s %6s %3s %6s %11s %11s %9s %7s %7s %8s %6s %5s %s\n" "" "" "" "" wall cpu cpu "" "" "" "/LAMMPS" "wall" "(neighbour pairs walls integrate measure other)"
for wl in $WORKLOADS; do
  IFS='|' read -r gen rate mu lephi leshear <<<"$(gen_args "$wl")"
  base=$(base_of "$wl")
  lecomp=${LE_COMPRESS:-20000}
  lestages=""
  [ "${LE_STAGES:-0}" != 0 ] && lestages="--compress-stages $LE_STAGES"
  leshear=${LE_SHEAR:-$leshear}
  for n in $NS; do
    [ "$wl" = poly-mu0 ] && [ "$n" != 5000 ] && continue  # one size shows the law's cost
    # LAMMPS once per variant and N (before the first workload of that variant)
    [ "$LAMMPS" = 1 ] && [ "$wl" != poly-mu0 ] && [ -z "${LMP_CPU[$base$n]:-}" ] && run_lammps "$base" "$n"
    tag=$wl$n
    steps=$(awk -v p="$PS" -v n="$n" 'BEGIN {s = int(p / n); if (s < 100) s = 100; print s}')
    [ -n "$STEPS" ] && steps=$STEPS
    # A packing of an older build whose checkpoint layout this one refuses: set aside (.old) and
    # prepared again (PREP=1), or skipped (PREP=0). (--stop-after-steps 1 only reads it.)
    probe=""
    [ -s "$WORK/$tag.ckpt" ] &&
      probe=$("$BIN/shear-sim" --resume "$WORK/$tag.ckpt" $ANYV --quiet --stop-after-steps 1 2>&1 >/dev/null || true)
    if grep -q 'checkpoint of layout' <<<"$probe"; then
      if [ "$PREP" != 1 ]; then echo "run-bench: $tag: the packing is of another checkpoint layout (PREP=0), skipped" >&2; continue; fi
      echo "run-bench: $tag: the packing is of another checkpoint layout: kept as $tag.ckpt.old, prepared again" >&2
      mv "$WORK/$tag.ckpt" "$WORK/$tag.ckpt.old"
    fi
    if [ ! -s "$WORK/$tag.ckpt" ]; then
      if [ "$PREP" != 1 ]; then echo "run-bench: $tag: no packing (PREP=0), skipped" >&2; continue; fi
      "$BIN/gsd-gen" $gen -n "$n" --seed 1 -o "$WORK/$tag.d.tsv"
      if [ -n "$lephi" ]; then
        # Lees-Edwards cube: compressed to lephi in lecomp steps, sheared for leshear steps, then
        # stopped (--stop-after-steps writes the checkpoint); the timed runs do the last $steps.
        "$BIN/shear-sim" --scene le --diameters "$WORK/$tag.d.tsv" --density 2500 --kn 5e5 --en 0.5 --mu "$mu" \
          --dt-frac 0.069 --phi "$lephi" --rate "$rate" --compress-steps "$lecomp" $lestages --steps $((leshear + steps)) \
          --seed 1 --quiet --checkpoint "$WORK/$tag.ckpt" --stop-after-steps $((lecomp + leshear)) --threads "$PREP_THREADS" \
          2>"$WORK/$tag.prep.err" >/dev/null || true
        [ -s "$WORK/$tag.ckpt" ] || { echo "run-bench: $tag: preparation failed (see $WORK/$tag.prep.err)" >&2; continue; }
      else
      # Above 5000 grains the box widens as sqrt(N/5000) from 5 d_max, so that the column (and the
      # compaction time) keeps the height of the 5000-grain cell.
      dmax=$([ "${wl%-mu0}" = mono ] && echo 0.05 || echo 0.1)
      box=$(awk -v n="$n" -v d="$dmax" 'BEGIN {f = n > 5000 ? sqrt(n / 5000) : 1; printf "%.6g", 5 * d * f}')
      "$BIN/shear-sim" --diameters "$WORK/$tag.d.tsv" --density 2500 --kn 5e5 --en 0.5 --mu "$mu" \
        --dt-frac 0.069 --pressure 1000 --rate "$rate" --steps "$steps" --seed 1 --quiet --lx "$box" --ly "$box" \
        --save-compacted "$WORK/$tag.ckpt" --threads "$PREP_THREADS" 2>"$WORK/$tag.prep.err" >/dev/null
      fi
    fi
    c0=""
    for t in $THREADS; do
      walls=(); cpus=(); lines=()
      for r in $(seq 1 "$REPS"); do
        out="$WORK/$tag.t$t.r$r"
        { time $TIME -f "RSS %M" "$BIN/shear-sim" --resume "$WORK/$tag.ckpt" $ANYV --threads "$t" --quiet --tsv \
          >"$out.tsv" 2>"$out.err"; } 2>>"$out.err" || true
        l=$(grep 'shear:' "$out.err") || {
          echo "run-bench: $tag ($t threads): shear-sim failed, $out.err:" >&2
          grep -v '^RSS \|^CPU \|^Command exited' "$out.err" | tail -3 >&2
          exit 1; }
        lines+=("$l")
        st=$(sed -E 's/.*shear: ([0-9]+) steps.*/\1/' <<<"$l")
        if [ -z "$c0" ]; then  # CPU time of the setup: the same run stopped after its first step
          total=$(sed -E 's/.*done: ([0-9]+) steps.*/\1/' <<<"$l")
          { time "$BIN/shear-sim" --resume "$WORK/$tag.ckpt" $ANYV --quiet \
            --stop-after-steps $((total - st + 1)) >/dev/null 2>/dev/null || true; } 2>"$WORK/$tag.setup.err"
          c0=$(cpu_of "$WORK/$tag.setup.err")
        fi
        walls+=("$(sed -E 's/.*shear: [0-9]+ steps, ([0-9.e+]+) particle-steps.*/\1/' <<<"$l")")
        cpus+=("$(awk -v n="$n" -v s="$st" -v c="$(cpu_of "$out.err")" -v c0="$c0" 'BEGIN {print n * s / (c - c0)}')")
      done
      if [ "$t" != 1 ] && [ -s "$WORK/$tag.t1.r1.tsv" ] && ! cmp -s "$out.tsv" "$WORK/$tag.t1.r1.tsv"; then
        echo "run-bench: $tag: the series with $t threads differs from 1 thread" >&2
      fi
      fp() { grep -o '; state [0-9a-f]*' "$1" || true; }
      if [ "$t" != 1 ] && [ -s "$WORK/$tag.t1.r1.err" ] && [ "$(fp "$out.err")" != "$(fp "$WORK/$tag.t1.r1.err")" ]; then
        echo "run-bench: $tag: the final state with $t threads differs from 1 thread (state fingerprint)" >&2
      fi
      medw=$(printf "%s\n" "${walls[@]}" | median)
      medc=$(printf "%s\n" "${cpus[@]}" | median)
      best=1; bd=""
      for r in $(seq 1 "$REPS"); do  # the repeat closest to the median gives the other columns
        d=$(awk -v a="${walls[$((r-1))]}" -v m="$medw" 'BEGIN {print (a-m)^2}')
        if [ -z "$bd" ] || awk -v a="$d" -v b="$bd" 'BEGIN {exit !(a < b)}'; then best=$r; bd=$d; fi
      done
      l=${lines[$((best-1))]}
      rss=$(awk '/^RSS/ {print $2}' "$WORK/$tag.t$t.r$best.err")
      nb=$(sed -E 's/.* ([0-9.e+]+) neighbours\/particle.*/\1/' <<<"$l")
      ct=$(sed -E 's/.* ([0-9.e+]+) contacts\/particle.*/\1/' <<<"$l")
      st=$(sed -E 's/.*shear: ([0-9]+) steps.*/\1/' <<<"$l")
      sp=$(sed -E 's/.*split %: neighbour ([0-9.-]+) pairs ([0-9.-]+) walls ([0-9.-]+) integrate ([0-9.-]+) measure ([0-9.-]+) other ([0-9.-]+).*/\1 \2 \3 \4 \5 \6/' <<<"$l")
      ref=${LMP_CPU[$base$n]:-}
      ratio=-
      [ "$t" = 1 ] && [ -n "$ref" ] && ratio=$(awk -v a="$medc" -v b="$ref" 'BEGIN {printf "%.2f", a / b}')
      [ "$t" = 1 ] && W1=$medw
      spd=$(awk -v a="$medw" -v b="${W1:-0}" 'BEGIN {if (b > 0) printf "%.2f", a / b; else print "-"}')
      printf "%-8s %6s %3s %6s %11.4g %11.4g %9.1f %7s %7s %8s %6s %5s %s\n" "$wl" "$n" "$t" "$st" "$medw" "$medc" \
        "$(awk -v m="$medc" 'BEGIN {print 1e9 / m}')" "$nb" "$ct" "$rss" "$ratio" "$spd" "$sp"
    done
  done
done

# --- size scan (compaction phase, poly, one thread) ----------------------------------------------
if [ -n "$SCAN" ]; then
  echo
  printf "%-8s %7s %6s %11s %9s %9s %s\n" scan N steps "p-steps/s" "ns/p-step" RSS_KiB "(cpu, compaction phase from the dilute column)"
  IFS='|' read -r gen rate mu lephi leshear <<<"$(gen_args poly)"
  for n in $SCAN; do
    steps=$(awk -v p="$PS" -v n="$n" 'BEGIN {s = int(p / n); if (s < 20) s = 20; print s}')
    [ -s "$WORK/scan$n.d.tsv" ] || "$BIN/gsd-gen" $gen -n "$n" --seed 1 -o "$WORK/scan$n.d.tsv"
    box=$(awk -v n="$n" 'BEGIN {f = n > 5000 ? sqrt(n / 5000) : 1; printf "%.6g", 0.5 * f}')  # column height of N = 5000
    run() {  # steps -> CPU seconds (and RSS in $WORK/scan.err)
      { time $TIME -f "RSS %M" "$BIN/shear-sim" --diameters "$WORK/scan$n.d.tsv" --density 2500 --kn 5e5 --en 0.5 \
        --mu 0.3 --dt-frac 0.069 --pressure 1000 --rate "$rate" --steps 100 --seed 1 --quiet --lx "$box" --ly "$box" \
        --stop-after-steps "$1" >/dev/null 2>"$WORK/scan.err" || true; } 2>>"$WORK/scan.err"
      cpu_of "$WORK/scan.err"
    }
    c0=$(run 1)
    cs=()
    for r in $(seq 1 "$REPS"); do cs+=("$(run $((steps + 1)))"); done
    c=$(printf "%s\n" "${cs[@]}" | median)
    rss=$(awk '/^RSS/ {print $2}' "$WORK/scan.err")
    v=$(awk -v n="$n" -v s="$steps" -v c="$c" -v c0="$c0" 'BEGIN {print n * s / (c - c0)}')
    printf "%-8s %7s %6s %11.4g %9.1f %9s\n" scan "$n" "$steps" "$v" "$(awk -v m="$v" 'BEGIN {print 1e9 / m}')" "$rss"
  done
fi
echo "# work directory: $WORK; load average: $(cut -d' ' -f1-3 /proc/loadavg); $(cat /proc/self/autogroup 2>/dev/null)" >&2
