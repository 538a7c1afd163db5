#!/usr/bin/env bash
# What the run length costs in the fitted constants, from one set of long runs (issue 9):
#
#   tradeoff/run-length.sh RUNS_DIR BIN_DIR OUT_DIR "T1 T2 ..." [STEADY_ARGS...]
#
# For every strain T: steady-extract --to-strain T over RUNS_DIR/*/run.h5 (the rows runs of strain
# T would give: a longer --strain changes no earlier row of a run) -> OUT_DIR/runs-sT.tsv, fit-phic
# --skip-small-groups -> OUT_DIR/constants-sT.tsv; then every T against the longest (paper-check
# --reference: shift in combined standard errors) -> OUT_DIR/check-sT-vs-sLONGEST.tsv, and one
# table of the steadiness per run and T -> OUT_DIR/steadiness.tsv (run, T, steady, plateau_start,
# n_eff, phi_s, phi_s_err). A strain whose fit fails (too few steady runs) is reported on stderr and
# left out. Example (profile long, strain 15, cut at 5 and 10):
#   tradeoff/run-length.sh build/long/runs build/bin build/long/run-length "5 10 15" --min-n-eff 8
set -euo pipefail
if [[ $# -lt 4 ]]; then
  echo "usage: tradeoff/run-length.sh RUNS_DIR BIN_DIR OUT_DIR \"T1 T2 ...\" [STEADY_ARGS...]" >&2
  exit 2
fi
runs=$1 bin=$2 out=$3 strains=$4
shift 4
shopt -s nullglob
files=("$runs"/*/run.h5)
if [[ ${#files[@]} -eq 0 ]]; then
  echo "run-length.sh: error: no RUNS_DIR/*/run.h5 under '$runs'" >&2
  exit 2
fi
for t in $strains; do
  awk -v t="$t" 'BEGIN { exit !(t + 0 > 0) }' || { echo "run-length.sh: error: strain '$t' must be a number > 0" >&2; exit 2; }
done
mkdir -p "$out"
longest=$(for t in $strains; do echo "$t"; done | sort -g | tail -1)
printf 'run\tT\tsteady\tplateau_start\tn_eff\tphi_s\tphi_s_err\tmu_eff\tmu_eff_err\n' >"$out/steadiness.tsv.tmp"
for t in $strains; do
  "$bin/steady-extract" "$@" --to-strain "$t" "${files[@]}" -o "$out/runs-s$t.tsv" 2>"$out/steady-s$t.log"
  # too few steady runs at a short cut: the fit fails; say so and leave that strain out
  if ! "$bin/fit-phic" --skip-small-groups "$out/runs-s$t.tsv" -o "$out/constants-s$t.tsv" 2>"$out/fit-s$t.log"; then
    echo "run-length.sh: strain $t: fit-phic failed ($(tail -1 "$out/fit-s$t.log")); left out of the comparison" >&2
    rm -f "$out/constants-s$t.tsv"
  fi
  awk -F'\t' -v t="$t" '/^#/ {next} !h {for (i = 1; i <= NF; i++) c[$i] = i; h = 1; next}
    {print $c["run"] "\t" t "\t" $c["steady"] "\t" $c["plateau_start"] "\t" $c["n_eff"] "\t" $c["phi_s"] "\t" $c["phi_s_err"] "\t" $c["mu_eff"] "\t" $c["mu_eff_err"]}' \
    "$out/runs-s$t.tsv" >>"$out/steadiness.tsv.tmp"
done
mv "$out/steadiness.tsv.tmp" "$out/steadiness.tsv"
[[ -s $out/constants-s$longest.tsv ]] || { echo "run-length.sh: error: no constants at the longest strain $longest" >&2; exit 1; }
for t in $strains; do
  [[ $t == "$longest" || ! -s $out/constants-s$t.tsv ]] && continue
  # exit 1 = a constant moved beyond --nsigma: that is a result here, not a failure
  "$bin/paper-check" "$out/constants-s$t.tsv" --reference "$out/constants-s$longest.tsv" \
    -o "$out/check-s$t-vs-s$longest.tsv" || [[ $? == 1 ]]
  echo "== strain $t against $longest (reference) =="
  "$bin/paper-check" --markdown "$out/constants-s$t.tsv" --reference "$out/constants-s$longest.tsv" || [[ $? == 1 ]]
done
