#!/usr/bin/env bash
# Tables and figure of the monodisperse mu(I) comparison (docs/validation.md) from the summaries
# of run-validation.sh, validation/lammps/run-lammps.sh and validation/run-le.sh.
#   validation/make-figure.sh [VALIDATION_OUT] [LAMMPS_OUT] [DOCS_FIGURES] [LE_OUT]
# (each OUT may lack its summary: the tables in DOCS_FIGURES are used then.)
set -euo pipefail
V=${1:-validation/out/budget}
L=${2:-validation/out/lammps}
F=${3:-docs/figures}
E=${4:-validation/out/le}
HERE=$(cd "$(dirname "$0")" && pwd)
if [ -s "$V/summary.tsv" ]; then
awk -F'\t' 'NR==1 {for (k=1;k<=NF;k++) c[$k]=k; print "I\tmu_eff\tmu_err\tphi_s\tphi_err\tsigma_n_over_P\trate_ratio\tmax_overlap"; next}
            $1 ~ /^muI-mono-/ && $c["exit"]==0 {print $c["I"] "\t" $c["mu_eff"] "\t" $c["mu_eff_err"] "\t" $c["phi_s"] "\t" $c["phi_s_err"] "\t" $c["sigma_n_over_P"] "\t" $c["shear_rate_measured_over_rate"] "\t" $c["max_overlap"]}' \
  "$V/summary.tsv" | { read -r h; echo "$h"; sort -g; } >"$F/validation-muI-cell.tsv"
fi
if [ -s "$L/summary.tsv" ]; then
  awk -F'\t' 'NR==1 {for (k=1;k<=NF;k++) c[$k]=k; print "I\tmu\tphi\tp_zz\tmu_total"; next}
              {print $c["I"] "\t" $c["mu_contact"] "\t" $c["phi"] "\t" $c["p_zz"] "\t" $c["mu_total"]}' \
    "$L/summary.tsv" | { read -r h; echo "$h"; sort -g; } >"$F/validation-muI-lammps.tsv"
fi
if [ -s "$E/summary-le.tsv" ]; then
  cp "$E/summary-le.tsv" "$F/validation-summary-le.tsv"
  for k in le lep cell12; do
    awk -F'\t' -v k="$k" 'NR==1 {print "I\tmu\tmu_err\tphi\tp_zz"; next}
        (k == "le" && $1 ~ /^le-phi/) || (k == "lep" && $1 ~ /^lep-/) || (k == "cell12" && $1 ~ /^cell12-/) {
          print $2 "\t" $3 "\t" $4 "\t" $5 "\t" $6 }' "$E/summary-le.tsv" |
      { read -r h; echo "$h"; sort -g; } >"$F/validation-muI-$k.tsv"
  done
fi
gnuplot -e "cell='$F/validation-muI-cell.tsv'; small='$F/shear-sim-muI.tsv'; lmp='$F/validation-muI-lammps.tsv'; le='$F/validation-muI-le.tsv'; lep='$F/validation-muI-lep.tsv'; c12='$F/validation-muI-cell12.tsv'; out='$F/validation-muI.png'" "$HERE/mu_of_I.gp"
echo "wrote $F/validation-muI.png"
