#!/usr/bin/env bash
# shear-sim's Lees-Edwards box against LAMMPS and the sawtooth cell (docs/validation.md, "mu(I)
# ... monodisperse"): 1000 grains of 2 cm, kn = 2e4 N/m, mu_p = 0.3, e_n = 0.5, strain 8.
#   validation/run-le.sh BIN_DIR [OUT_DIR]
# Runs (skipping finished ones), all under nice 19, one at a time:
#   le-phiPHI   constant volume at the (phi, gdot) of the LAMMPS rows (LE_CASES)
#   lep-IIN     constant sigma_zz = 1000 Pa (--pressure) at I = IN (LEP_CASES)
#   le540-phi0.5925  a 540-grain cube (8.1 d wide) at phi = 0.5925
#   cell12-I0.03     the sawtooth cell 12 d x 12 d (2025 grains), I = 0.03, kappa = 1e3, strain 3
#   cell8-base, cell8-teeth2d, cell8-noslip   the 8 d x 8 d cell (900 grains) at I = 0.03: default,
#                    teeth 2 d long and high, without slip compensation; teeth 2 d at I = 0.1 (strain 4)
#   cell8-strain8, cellpoly, lepoly   the mechanism: mono cell to strain 8; 10 % polydisperse cell and box
# (OTHERS=0: only the le-phi and lep cases.)
# and writes OUT_DIR/summary-le.tsv: means over strain 4-8 (cell: second half), mu = ratio of
# the mean contact stresses -sigma_xz/sigma_zz (as LAMMPS; the cell: of its bulk slab), its
# standard error from 4 blocks,
# I = gdot d sqrt(rho/p_zz) with p_zz the mean total normal stress, phi, p_zz.
set -euo pipefail
BIN=${1:?usage: run-le.sh BIN_DIR [OUT_DIR]}
OUT=${2:-validation/out/le}
LE_CASES=${LE_CASES:-"0.5925:0.47 0.585:1.6 0.56:8.9"}
LEP_CASES=${LEP_CASES:-"0.03:0.9486832981 0.1:3.16227766"}
mkdir -p "$OUT"
gen() { local f="$OUT/diam-$1.tsv"; [ -s "$f" ] || "$BIN/gsd-gen" --dist mono --diameter 0.02 -n "$1" --seed 1 -o "$f"; echo "$f"; }
run() {  # run NAME ARGS...
  local name=$1; shift
  [ -f "$OUT/$name.done" ] && return 0
  nice -n 19 "$BIN/shear-sim" "$@" --quiet --tsv >"$OUT/$name.tsv" 2>"$OUT/$name.err"
  touch "$OUT/$name.done"
}
LE="--scene le --kn 2e4 --mu 0.3 --en 0.5 --strain 8 --output-every 0.05"
for c in $LE_CASES; do run "le-phi${c%%:*}" $LE --diameters "$(gen 1000)" --phi "${c%%:*}" --rate "${c##*:}"; done
for c in $LEP_CASES; do run "lep-I${c%%:*}" $LE --diameters "$(gen 1000)" --phi 0.59 --pressure 1000 --rate "${c##*:}"; done
# OTHERS=0 runs only the LE_CASES and LEP_CASES (e.g. more inertial numbers in another OUT_DIR).
if [[ ${OTHERS:-1} != 0 ]]; then
run le540-phi0.5925 $LE --diameters "$(gen 540)" --phi 0.5925 --rate 0.47
run cell12-I0.03 --diameters "$(gen 2025)" --pressure 1000 --rate 0.9486832981 --mu 0.3 --en 0.5 --kappa 1e3 \
  --strain 3 --output-every 0.02 --lx 0.24 --ly 0.24
C8="--pressure 1000 --rate 0.9486832981 --mu 0.3 --en 0.5 --kappa 1e3 --strain 3 --output-every 0.02 --lx 0.16 --ly 0.16"
run cell8-base --diameters "$(gen 900)" $C8
run cell8-teeth2d --diameters "$(gen 900)" $C8 --tooth-height 0.04 --tooth-length 0.04
run cell8-noslip --diameters "$(gen 900)" $C8 --no-slip-compensation
run cell8-teeth2d-I0.1 --diameters "$(gen 900)" --pressure 1000 --rate 3.16227766 --mu 0.3 --en 0.5 --kappa 1e3 \
  --strain 4 --output-every 0.02 --lx 0.16 --ly 0.16 --tooth-height 0.04 --tooth-length 0.04
# The mechanism (docs/validation.md): the monodisperse 8 d cell at strain 8 crystallises; a 10 %
# polydisperse mix (D1, eta 1, [1.8, 2.2] cm) in the same cell and in the periodic box at 1 kPa.
run cell8-strain8 --diameters "$(gen 900)" ${C8/--strain 3/--strain 8}
pgen() { local f="$OUT/diam-poly-$1.tsv"; [ -s "$f" ] || "$BIN/gsd-gen" --dist D1 --eta 1 --dmin 0.018 --dmax 0.022 -n "$1" --seed 1 -o "$f"; echo "$f"; }
run cellpoly --diameters "$(pgen 900)" ${C8/--strain 3/--strain 8}
run lepoly $LE --diameters "$(pgen 1000)" --phi 0.59 --pressure 1000 --rate 0.9486832981
fi
printf 'case\tI\tmu\tmu_err\tphi\tp_zz\trows\n' >"$OUT/summary-le.tsv"
for f in "$OUT"/le-*.tsv "$OUT"/lep-*.tsv "$OUT"/le540-*.tsv "$OUT"/lepoly.tsv "$OUT"/cell12-*.tsv "$OUT"/cell8-*.tsv "$OUT"/cellpoly.tsv; do
  [ -s "$f" ] || continue
  awk -F'\t' -v name="$(basename "$f" .tsv)" -v d=0.02 -v rho=2500 '
    /^# rate: / { g = $0; sub(/^# rate: /, "", g) }
    /^#/ { next }
    !hdr { for (k = 1; k <= NF; k++) c[$k] = k; hdr = 1; next }
    { n++; S[n] = $c["strain"]; ZZ[n] = $c["sigma_zz"]; XZ[n] = $c["sigma_xz"]; PH[n] = $c["phi_s"]
      T[n] = ("sigma_zz_total" in c) ? $c["sigma_zz_total"] : $c["sigma_zz"] + $c["sigma_kin_zz"] }
    END { lo = (name ~ /^cell/) ? S[n] / 2 : 4; i0 = 0; for (k = 1; k <= n; k++) if (S[k] >= lo - 1e-9) { i0 = k; break }
          m = n - i0 + 1; zz = 0; xz = 0; ph = 0; t = 0
          for (k = i0; k <= n; k++) { zz += ZZ[k]; xz += XZ[k]; ph += PH[k]; t += T[k] }
          nb = 4; L = int(m / nb); s = 0; s2 = 0
          for (b = 0; b < nb; b++) { bz = 0; bx = 0; for (j = i0 + b * L; j < i0 + (b + 1) * L; j++) { bz += ZZ[j]; bx += XZ[j] }
                                     mu = -bx / bz; s += mu; s2 += mu * mu }
          e = (s2 - s * s / nb) / (nb - 1); e = sqrt(e > 0 ? e : 0) / sqrt(nb)
          p = t / m
          printf "%s\t%.4g\t%.4f\t%.4f\t%.4f\t%.4g\t%d\n", name, g * d * sqrt(rho / p), -xz / zz, e, ph / m, p, m }' "$f" >>"$OUT/summary-le.tsv"
done
column -t -s $'\t' "$OUT/summary-le.tsv"
