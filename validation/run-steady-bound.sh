#!/usr/bin/env bash
# Evidence for shear-sim's steady-state bound (docs/extremes.md, bound 5; issue 9 and issue 3's
# "each shears to steady state"): nearly elastic grains in the sawtooth cell at constant pressure,
# below, near and above the kinetic-theory bound I_max(e_eff) (src/polyshear/scene/kinetic_bound.h).
#
#   validation/run-steady-bound.sh [BUILD_BIN_DIR] [OUT_DIR]      (make -f Makefile.workflow steady-bound)
#
# 200 grains of 2 cm (gsd-gen --dist mono), P = 1000 Pa, rho = 2500 kg/m^3, kappa = 1e4,
# dt = t_c/50 (default), strain 30, output every 0.05; one run after the other, nice 19, about
# 8 CPU-minutes in all (most of it I = 0.2). A current shear-sim refuses the cases above I_max
# (exit 2: the row says "refused"); the evidence above the bound was made with the binary of
# commit 341b9cf, from before the refusal (BUILD_BIN_DIR of that commit reproduces it).
#
# OUT_DIR/summary.tsv, one row per case: exit code, I_cw, e_eff = e_n - 1.5 mu exp(-3 mu),
# I_max, I_cw/I_max; over strain >= 20: phi_s, the bulk shear rate over the imposed one (the
# cell's wall slip), the bulk I = I_cw x that ratio, the kinetic theory's I at the measured phi_s
# (the formula of kinetic_bound.h, repeated below for the table only), sigma_n + kinetic part
# over P; steady-extract's verdict (steady, plateau start; --min-n-eff 8) and the gap H at strain
# 5 and at the end (dilation without end: H keeps growing); the largest overlap (of the smaller
# diameter) and the energy residual (W - dE - D)/W over the second half, as run-validation.sh.
set -euo pipefail
BIN=${1:-build/bin}
OUT=${2:-validation/out/steady-bound}
mkdir -p "$OUT"
D=0.02 P=1000 RHO=2500
diam="$OUT/mono200.tsv"
[ -s "$diam" ] || "$BIN/gsd-gen" --dist mono --diameter $D -n 200 --seed 1 -o "$diam"
# name I mu en
CASES=${CASES:-"
e99-mu1e-4-I0.2 0.2 1e-4 0.99
e99-mu1e-4-I0.3 0.3 1e-4 0.99
e99-mu1e-4-I0.5 0.5 1e-4 0.99
e99-mu0.9-I0.5 0.5 0.9 0.99
e99-mu0.9-I0.7 0.7 0.9 0.99
e99-mu0.3-I1 1 0.3 0.99
e90-mu1e-4-I0.7 0.7 1e-4 0.9
e90-mu1e-4-I1 1 1e-4 0.9
e90-mu1e-4-I1.5 1.5 1e-4 0.9
"}
while read -r name I mu en; do
  [ -n "${name:-}" ] || continue
  [ -f "$OUT/$name.done" ] && continue
  rate=$(awk -v I="$I" -v P=$P -v r=$RHO -v d=$D 'BEGIN {printf "%.10g", I*sqrt(P/r)/d}')
  rc=0 t0=$(date +%s)
  OMP_WAIT_POLICY=passive nice -n 19 "$BIN/shear-sim" --diameters "$diam" --pressure $P --rate "$rate" \
    --mu "$mu" --en "$en" --kappa 1e4 --strain 30 --output-every 0.05 --run-id "$name" --tsv --quiet \
    --threads 1 >"$OUT/$name.tsv" 2>"$OUT/$name.err" || rc=$?
  echo "$rc $(( $(date +%s) - t0 )) $I $mu $en" >"$OUT/$name.done"
done <<<"$CASES"

# Kinetic theory of Lun et al. (1984), homogeneous simple shear: I(phi, e) (kinetic_bound.h).
KT='function kt(phi, e,   g, et, pg, f1, f2, f5, sp) { sp = sqrt(3.141592653589793); g = (2 - phi) / (2 * (1 - phi)^3)
      et = 0.5 * (1 + e); pg = phi * g; f1 = phi * (1 + 2 * (1 + e) * pg)
      f2 = 5 * sp / 96 * ((1 + 1.6 * et * pg) * (1 + 1.6 * et * (3 * et - 2) * pg) / (et * (2 - et) * g) + 768 / (25 * 3.141592653589793) * et * phi * pg)
      f5 = 12 / sp * (1 - e * e) * phi * pg; return sqrt(f5 / (f1 * f2)) }
    function ktmax(e,   p, m, v) { m = 0; for (p = 0.001; p <= 0.64; p += 0.001) { v = kt(p, e); if (v > m) m = v }; return m }'
printf 'case\texit\twall_s\te_n\tmu_p\tI_cw\te_eff\tI_max\tI_over_I_max\tphi_s\tbulk_rate_over_rate\tI_bulk\tI_kt_at_phi\tI_bulk_over_I_kt\tsigma_over_P\tsteady\tplateau_start\tgap_at_5\tgap_end\tmax_overlap\tenergy_residual\n' >"$OUT/summary.tsv"
for done in "$OUT"/*.done; do
  name=$(basename "$done" .done)
  read -r rc ws I mu en <"$done"
  verdict=$("$BIN/steady-extract" --min-n-eff 8 "$OUT/$name.tsv" 2>/dev/null | awk -F'\t' '/^#/ {next} !h {for (k = 1; k <= NF; k++) c[$k] = k; h = 1; next}
            {print $c["steady"] "\t" $c["plateau_start"]}') || verdict=$'nan\tnan'
  [ -n "$verdict" ] || verdict=$'nan\tnan'
  awk -F'\t' -v name="$name" -v rc="$rc" -v ws="$ws" -v I="$I" -v mu="$mu" -v en="$en" -v P=$P -v verdict="$verdict" "$KT"'
    /^# rate:/ { r = $0; sub(/.*: /, "", r) }
    /^#/ { next }
    !h { for (k = 1; k <= NF; k++) c[$k] = k; h = 1; next }
    { s = $c["strain"]; H = $c["height"]; if (s <= 5) H5 = H
      if ($c["max_overlap"] + 0 > mo) mo = $c["max_overlap"] + 0
      if (s >= 15) { e = $c["kinetic_energy"] + $c["elastic_energy"]
        if (!m) { w0 = $c["plate_work"]; d0 = $c["energy_dissipated"]; e0 = e; m = 1 }
        w1 = $c["plate_work"]; d1 = $c["energy_dissipated"]; e1 = e }
      if (s >= 20) { n++; phi += $c["phi_s"]; g += $c["shear_rate_measured"]; sn += $c["sigma_n"] + $c["sigma_kin_zz"] } }
    END { ee = en - 1.5 * mu * exp(-3 * mu); if (ee < 0) ee = 0; im = ktmax(ee)
          res = (m && w1 != w0) ? sprintf("%.2g", ((w1 - w0) - (e1 - e0) - (d1 - d0)) / (w1 - w0)) : "nan"
          if (rc != 0 || n == 0) { printf "%s\t%s\t%s\t%s\t%s\t%s\t%.3f\t%.3f\t%.2f\tnan\tnan\tnan\tnan\tnan\tnan\t%s\tnan\tnan\tnan\tnan\n", name, (rc == 2 ? "2 (refused)" : rc), ws, en, mu, I, ee, im, I / im, verdict; exit }
          phi /= n; br = g / n / r; ik = kt(phi, ee)
          printf "%s\t%s\t%s\t%s\t%s\t%s\t%.3f\t%.3f\t%.2f\t%.3f\t%.2f\t%.3f\t%.3f\t%.2f\t%.2f\t%s\t%.3f\t%.3f\t%.3g\t%s\n", name, rc, ws, en, mu, I, ee, im, I / im,
                 phi, br, I * br, ik, I * br / ik, sn / n / P, verdict, H5, H, mo, res }' "$OUT/$name.tsv" >>"$OUT/summary.tsv"
done
column -t -s $'\t' "$OUT/summary.tsv"
