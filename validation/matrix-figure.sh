#!/usr/bin/env bash
# The stability matrix of issue 3 in one figure (docs/validation.md, "The matrix complete"): phi_s
# against strain for each of the 16 points (equal 2 cm spheres and the 10:1 D3 mix, mu_p 1e-4 and
# 0.9, e_n 0.1 and 0.99, I_cw 1e-3 and 1), with steady-extract's plateau (start and mean, --min-n-eff 8)
# drawn in. The four e_n = 0.99 points at I = 1 are refused by shear-sim (no steady state at constant
# pressure, docs/extremes.md bound 5); their panels show the point below the bound that replaces them.
#   validation/matrix-figure.sh [BIN] [OUT_ROOT] [FIGURE_DIR]
# OUT_ROOT holds run-validation.sh's steady/, steady-long/ and run-steady-bound.sh's steady-bound/.
set -euo pipefail
BIN=${1:-build/bin}
O=${2:-validation/out}
F=${3:-docs/figures}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# panel: file|title (row-major: rows mono I 1e-3, mono I 1, 10:1 I 1e-3, 10:1 I 1; columns
# mu_p 1e-4 e_n 0.1, mu_p 1e-4 e_n 0.99, mu_p 0.9 e_n 0.1, mu_p 0.9 e_n 0.99)
panels=(
  "steady-long/ext-mono-I1e-3-mu1e-4-en0.1.tsv|mono I 1e-3, mu 1e-4, e 0.1"
  "steady-long/ext-mono-I1e-3-mu1e-4-en0.99.tsv|mono I 1e-3, mu 1e-4, e 0.99"
  "steady/ext-mono-I1e-3-mu0.9-en0.1.tsv|mono I 1e-3, mu 0.9, e 0.1"
  "steady-long/ext-mono-I1e-3-mu0.9-en0.99.tsv|mono I 1e-3, mu 0.9, e 0.99"
  "steady-long/ext-mono-I1-mu1e-4-en0.1.tsv|mono I 1, mu 1e-4, e 0.1"
  "steady-bound/e99-mu1e-4-I0.2.tsv|mono mu 1e-4, e 0.99: I 0.2 (I 1 refused)"
  "steady-long/ext-mono-I1-mu0.9-en0.1.tsv|mono I 1, mu 0.9, e 0.1"
  "steady-bound/e99-mu0.9-I0.5.tsv|mono mu 0.9, e 0.99: I 0.5 (I 1 refused)"
  "steady/ext-d3-I1e-3-mu1e-4-en0.1.tsv|10:1 I 1e-3, mu 1e-4, e 0.1"
  "steady/ext-d3-I1e-3-mu1e-4-en0.99-strain4.tsv|10:1 I 1e-3, mu 1e-4, e 0.99"
  "steady/ext-d3-I1e-3-mu0.9-en0.1-strain3.tsv|10:1 I 1e-3, mu 0.9, e 0.1"
  "steady/ext-d3-I1e-3-mu0.9-en0.99.tsv|10:1 I 1e-3, mu 0.9, e 0.99"
  "steady-long/ext-d3-I1-mu1e-4-en0.1.tsv|10:1 I 1, mu 1e-4, e 0.1"
  "steady-long/ext-d3-I0.2-mu1e-4-en0.99.tsv|10:1 mu 1e-4, e 0.99: I 0.2 (I 1 refused)"
  "steady-long/ext-d3-I1-mu0.9-en0.1.tsv|10:1 I 1, mu 0.9, e 0.1"
  "steady/ext-d3-I0.5-mu0.9-en0.99.tsv|10:1 mu 0.9, e 0.99: I 0.5 (I 1 refused)"
)
printf 'panel\tfile\tsteady\tplateau_start\tn_eff\tphi_s\tphi_s_err\tmu_eff\tmu_eff_err\n' >"$tmp/verdicts.tsv"
k=0
for p in "${panels[@]}"; do
  k=$((k + 1))
  f=$O/${p%%|*}
  [[ -s $f ]] || { echo "matrix-figure.sh: error: missing $f" >&2; exit 2; }
  # strain, phi_s: at most about 500 points per panel
  rows=$(grep -vc '^#' "$f")
  awk -F'\t' -v every=$(( rows / 500 + 1 )) '/^#/ {next} !h {for (i = 1; i <= NF; i++) c[$i] = i; h = 1; next}
    (n++ % every) == 0 {print $c["strain"] "\t" $c["phi_s"]}' "$f" >"$tmp/s$k.tsv"
  "$BIN/steady-extract" --min-n-eff 8 "$f" 2>/dev/null |
    awk -F'\t' -v k="$k" -v f="${p%%|*}" '/^#/ {next} !h {for (i = 1; i <= NF; i++) c[$i] = i; h = 1; next}
      {print k "\t" f "\t" $c["steady"] "\t" $c["plateau_start"] "\t" $c["n_eff"] "\t" $c["phi_s"] "\t" $c["phi_s_err"] "\t" $c["mu_eff"] "\t" $c["mu_eff_err"]}' >>"$tmp/verdicts.tsv"
done
cp "$tmp/verdicts.tsv" "$F/validation-matrix-verdicts.tsv"
{
  echo "set terminal pngcairo size 1600,1300 font 'sans,9'"
  echo "set output '$F/validation-matrix.png'"
  echo "set multiplot layout 4,4 title 'Issue 3 stability matrix: phi_s against strain (grey), steady-extract plateau mean from its start (red; dashed: not steady)' font 'sans,11'"
  echo "set xlabel 'strain'; set ylabel 'phi_s'; unset key; set grid"
  k=0
  for p in "${panels[@]}"; do
    k=$((k + 1))
    read -r st ps ne ph < <(awk -F'\t' -v k="$k" '$1 == k {print $3, $4, $5, $6}' "$tmp/verdicts.tsv")
    verdict=$([[ $st == 1 ]] && echo "steady" || echo "not steady")
    echo "set title \"${p#*|}\\n$verdict from $(printf '%.3g' "$ps"), n_eff $(printf '%.3g' "$ne"), phi_s $(printf '%.4f' "$ph")\""
    lt=$([[ $st == 1 ]] && echo "lw 2.5" || echo "lw 2.5 dt 2")
    smax=$(awk 'END {print $1}' "$tmp/s$k.tsv")
    echo "set xrange [0:$smax]; set samples 400"
    echo "plot '$tmp/s$k.tsv' u 1:2 w l lc rgb '#999999', '+' u (\$1 >= $ps ? \$1 : NaN):($ph) w l lc rgb '#cc0000' $lt"
  done
  echo "unset multiplot"
} >"$tmp/plot.gp"
gnuplot "$tmp/plot.gp"
echo "wrote $F/validation-matrix.png and $F/validation-matrix-verdicts.tsv"
