#!/usr/bin/env bash
# Verdicts of the stability grid (tradeoff/extremes-design.sh, run by tradeoff/run-design.sh).
#
#   tradeoff/analyse-extremes.sh DESIGN RUNS_DIR [BIN_DIR] > extremes.tsv
#
# One row per point (the run at dt-frac DT; its half-step twin, when run, gives the dt check):
#   exit          shear-sim's exit code (1 = blow-up or another runtime failure);
#   max_overlap   the largest overlap over the run (series max_overlap, delta / smaller diameter);
#   omega         the overlap predicted for a smallest grain hit by a largest one at the relative
#                 speed of the shear, I_cw kappa^(-1/2) (d_max/d_aw)^(3/2) (d_max/d_min) (docs/extremes.md);
#   omega_L       omega d_min/d_max, the largest grains' collision number (shear-sim refuses > 0.05);
#   energy_res    (W - dE - D) / W over the second half of the run: W the work of the plates, dE the
#                 change of kinetic + elastic energy, D the dissipation (dashpots + sliding), as in
#                 validation/run-validation.sh;
#   phi_s mu_eff Z_c Tg* (= T_g rho / P)   plateau means and errors (steady-extract), dimensionless;
#   z_dt          largest |difference| over those four between DT and DT/2, in combined errors;
#   z_P           the same against the point at the other pressure (50 vs 1000 Pa), if run.
# pass = exit 0 and max_overlap <= OV_TOL (0.05) and |energy_res| <= E_TOL (0.02) and z_dt, z_P
# <= Z_TOL (3) where present (the Lees-Edwards box, scene le, has no plates: no energy check). A failed check is named in the column `fails`. A run that shear-sim
# refused up front (exit 2, a violated bound; its .err names it) gets pass = refused; one whose only
# failed check is the overlap, with omega_L above shear-sim's warning bound WARN_OML (0.0125) or
# a static overlap warning in its .err (shear-sim warned up front), gets pass = warned. RUNS_OUT=FILE also
# writes the per-run table (the half-step twins included) to FILE.
set -euo pipefail
design=$1 runs=$2 bin=${3:-build/bin}
OV_TOL=${OV_TOL:-0.05} E_TOL=${E_TOL:-0.02} Z_TOL=${Z_TOL:-3} WARN_OML=${WARN_OML:-0.0125}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
printf 'id\tpoint\ttwin\tgsd\tmu_p\ten\tpressure\tI_cw\tkappa\tdt_frac\tstrain\texit\tcpu\tn_particles\tmax_overlap\tomega\tomega_L\tenergy_res\tphi_s\tphi_s_err\tmu_eff\tmu_eff_err\tZ_c\tZ_c_err\tTg\tTg_err\tn_eff\tscene\tstatic_warned\n' >"$tmp/runs.tsv"
while IFS=$'\t' read -r id point twin tier gsd mu en P I k dt box h strain oe sf seed scene _rest; do
  scene=${scene:-cell}
  [[ -f $runs/$id.rc ]] || continue
  rc=$(cat "$runs/$id.rc")
  cpu=$(tail -n 1 "$runs/$id.cpu" 2>/dev/null | awk '{print $1 + $2}' || echo nan)
  # d_max/d_min of the grains of the run (the diameters file of run-design.sh), for omega_L
  ratio=$(awk -F'\t' '/^#/ || $1 == "d" {next} {d = $1 + 0; if (!mn || d < mn) mn = d; if (d > mx) mx = d}
    END {if (mn > 0) printf "%.10g", mx / mn; else print "nan"}' "$runs/diam-$gsd-b$box-h$h-s$seed.tsv" 2>/dev/null || echo nan)
  bal=$(awk -F'\t' -v strain="$strain" -v I="$I" -v k="$k" -v ratio="$ratio" -v scene="$scene" '/^# n_particles:/ {n = $0; sub(/.*: /, "", n)}
    /^# collision_overlap_estimate:/ {ce = $0; sub(/.*: /, "", ce)}
    /^# d_aw:/ {daw = $0; sub(/.*: /, "", daw)} /^# dmin:/ {dmin = $0; sub(/.*: /, "", dmin)} /^# dmax:/ {dmax = $0; sub(/.*: /, "", dmax)}
    /^#/ {next}
    !h {for (j = 1; j <= NF; j++) c[$j] = j; h = 1; next}
    { if ($c["max_overlap"] + 0 > mo) mo = $c["max_overlap"] + 0
      if ($c["strain"] >= strain / 2) { e = $c["kinetic_energy"] + $c["elastic_energy"]
        if (!m) { w0 = $c["plate_work"]; d0 = $c["energy_dissipated"]; e0 = e; m = 1 }
        w1 = $c["plate_work"]; d1 = $c["energy_dissipated"]; e1 = e } }
    END { r = (m && w1 != w0 && scene != "le") ? ((w1 - w0) - (e1 - e0) - (d1 - d0)) / (w1 - w0) : "nan"
          if (dmin == "" || dmin == "nan") dmin = daw; if (dmax == "" || dmax == "nan") dmax = daw
          om = (daw > 0) ? I / sqrt(k) * (dmax / daw)^1.5 * (dmax / dmin) : "nan"
          # the grains of the run (shear-sim attribute), when known: omega = E / (0.5 sqrt(pi/6))
          if (ce != "") om = ce / (0.5 * sqrt(3.14159265358979 / 6))
          oml = (om == "nan") ? "nan" : (ratio != "nan" ? om / ratio : om * dmin / dmax)
          printf "%s\t%.4g\t%.4g\t%.4g\t%s\n", (n == "" ? "nan" : n), mo, om, oml, r }' "$runs/$id.tsv")
  if [[ $rc == 2 ]]; then  # refused: the omega of the message, if the collision bound refused it
    om2=$(grep -o '(d_max/d_min) = [0-9.e+-]*' "$runs/$id.err" 2>/dev/null | head -n 1 | awk '{print $3}' || true)
    [[ -z $om2 ]] || bal=$(awk -v b="$bal" -v o="$om2" -v r="$ratio" 'BEGIN {split(b, f, "\t"); printf "%s\t%s\t%.4g\t%.4g\t%s", f[1], f[2], o, o / r, f[5]}')
  fi
  st="nan	nan	nan	nan	nan	nan	nan	nan	nan"
  if [[ $rc == 0 ]]; then
    st=$("$bin/steady-extract" "$runs/$id.tsv" 2>/dev/null | awk -F'\t' -v P="$P" '/^#/ {next} !h {for (i = 1; i <= NF; i++) c[$i] = i; h = 1; next}
      {f = 2500 / P; printf "%s\t%s\t%s\t%s\t%s\t%s\t%.6g\t%.6g\t%s\n", $c["phi_s"], $c["phi_s_err"], $c["mu_eff"], $c["mu_eff_err"], $c["Z_c"], $c["Z_c_err"], $c["T_g"] * f, $c["T_g_err"] * f, $c["n_eff"]}') || true
    [[ -n $st ]] || st="nan	nan	nan	nan	nan	nan	nan	nan	nan"
  fi
  # shear-sim warned up front of static overlaps beyond 5 % (docs/extremes.md, bound 6)
  sw=0; grep -q 'warning: .*static overlap' "$runs/$id.err" 2>/dev/null && sw=1
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$id" "$point" "$twin" "$gsd" "$mu" "$en" "$P" "$I" "$k" "$dt" "$strain" "$rc" "$cpu" "$bal" "$st" "$scene" "$sw" >>"$tmp/runs.tsv"
done < <(grep -v '^#' "$design" | tail -n +2)
[[ -n ${RUNS_OUT:-} ]] && cp "$tmp/runs.tsv" "$RUNS_OUT"
awk -F'\t' -v OFS='\t' -v ov="$OV_TOL" -v et="$E_TOL" -v zt="$Z_TOL" -v wl="$WARN_OML" '
  function z(a, b,   m, k, d, e, q) { m = "nan"; split("phi_s mu_eff Z_c Tg", q, " ")
    for (k = 1; k <= 4; k++) { d = V[a, q[k]] - V[b, q[k]]; e = sqrt(V[a, q[k] "_err"]^2 + V[b, q[k] "_err"]^2)
      if (V[a, q[k]] == "nan" || V[b, q[k]] == "nan" || e == 0) continue
      d = (d < 0 ? -d : d) / e; if (m == "nan" || d > m) m = d }
    return m }
  NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; print $0, "z_dt", "z_P", "pass", "fails"; next }
  { n++; R[n] = $0
    for (q in c) V[n, q] = $c[q]
    if ($c["twin"] == 1) tw[$c["point"]] = n; else { main[$c["point"]] = n; order[++m] = $c["point"] } }
  END { for (j = 1; j <= m; j++) { p = order[j]; a = main[p]
      zd = (p in tw) ? z(a, tw[p]) : "nan"
      other = p; if (p ~ /-P1000-/) sub(/-P1000-/, "-P50-", other); else sub(/-P50-/, "-P1000-", other)
      zp = (other in main) ? z(a, main[other]) : "nan"
      if (V[a, "exit"] == 2) { print R[a], "nan", "nan", "refused", "refused-up-front"; continue }
      f = ""
      if (V[a, "exit"] != 0) f = f "exit" V[a, "exit"] ","
      if (p in tw && V[tw[p], "exit"] != 0) f = f "half-dt-exit" V[tw[p], "exit"] ","
      if (V[a, "max_overlap"] + 0 > ov) f = f "overlap,"
      r = V[a, "energy_res"]
      if (V[a, "scene"] != "le" && (r == "nan" || (r < 0 ? -r : r) > et)) f = f "energy,"
      if (zd != "nan" && zd > zt) f = f "dt,"
      if (zp != "nan" && zp > zt) f = f "pressure,"
      sub(/,$/, "", f)
      # Only the overlap check failed and shear-sim warned up front (omega_L above its warning
      # bound, docs/extremes.md bound 2, or the static overlap estimate above 5 %, bound 6):
      # verdict "warned".
      v = (f == "") ? 1 : (f == "overlap" && (V[a, "omega_L"] + 0 > wl || V[a, "static_warned"] == 1)) ? "warned" : 0
      print R[a], (zd == "nan" ? "nan" : sprintf("%.3g", zd)), (zp == "nan" ? "nan" : sprintf("%.3g", zp)), v, (f == "" ? "-" : f) } }' "$tmp/runs.tsv"
