#!/usr/bin/env bash
# Validation runs of shear-sim (issue 3): not part of the test suite. Results: docs/validation.md.
#
#   validation/run-validation.sh [BUILD_BIN_DIR] [OUT_DIR]
#
# PROFILE=budget (default): what docs/validation.md reports (about 20 minutes on the shared
#   2-core machine: mu(I) at 4 I, mono extremes at I = 1 and 0.01 (all mu_p x e_n) and 1e-3
#   (e_n = 0.1), the 10:1 mix at I = 1 with e_n = 0.1); PROFILE=full: the issue's full matrix
#   (I down to 1e-3 for the 10:1 mix, both e_n, larger systems, longer strains: many core-hours;
#   not run); PROFILE=smoke: a check of the script (about 10 minutes, two D3 compactions);
#   PROFILE=steady: the issue's stability matrix sheared to steady state (mu_p {1e-4, 0.9} x
#   e_n {0.1, 0.99} x {mono 200 grains, 10:1 D3 1500 grains} x I {1e-3, 1}: strain 10 at I = 1,
#   2 (mono) and 1 (10:1) at I = 1e-3 (STRAIN_I1 replaces the 10, STRAIN_LOW_MONO the 2,
#   STRAIN_LOW_D3 the 1); kappa 1e4 at I = 1, 1e3 at I = 1e-3; dt = t_c/50, but
#   t_c/20 for the 10:1 mix at e_n = 0.99 (DT_FRAC_ELASTIC_D3); about 2-3 CPU-hours, most of it
#   the four 10:1 runs at I = 1e-3, 30 CPU-minutes per strain at e_n = 0.1). Its summary adds
#   steady-extract's verdict (steady, plateau start, n_eff; --min-n-eff 8 as the quick
#   profile) for every run.
#
# 1. Numerical stability at the extremes: mu_p in {1e-4, 0.9} x e_n in {0.1, 0.99} x size ratio
#    {1 (mono, 2 cm), 10 (D3, eta = 2, [1, 10] cm)} x inertial number I (IS_MONO, IS_D3). Each run
#    must shear to its strain without a blow-up (exit 0). The summary reports the largest overlap
#    (relative to the smaller diameter; tolerance 0.1, blow-up bound 0.25) and the energy balance
#    over the second half of the run: plate work W against the change of kinetic + elastic energy
#    plus the energy dissipated by the dashpots and by sliding, residual = (W - dE - D) / W
#    (tolerance 0.01 for mu_p <= 0.3, 0.03 for mu_p = 0.9: the sliding loss is booked to first
#    order in dt, docs/validation.md).
# 2. Monodisperse mu_p = 0.3, e_n = 0.5 at I in IS_MU: mu_eff(I), phi_s(I) over the second half of
#    the run, for the comparison with published DEM and with LAMMPS (validation/lammps/).
#
# I = rate d_aw sqrt(rho/P) (the paper's I_cw; d_aw = d for mono). P = 1000 Pa, rho = 2500 kg/m^3.
# Stiffness: kappa = 1e3 for mono (1e4 for the mono extremes at I = 1), 1e4 for D3: the 10:1 mix
# at I = 1 needs kappa >= 1e4 so that the collision-overlap estimate of docs/shear-sim.md stays
# below the blow-up bound (shear-sim refuses the corner otherwise, exit 2).
# Every run writes OUT_DIR/<case>.tsv (the series) and .err (stderr); OUT_DIR/summary.tsv has one
# row per run. Runs are independent: re-running skips cases that are done.
# SIZES="mono d3" selects the size classes; CASES="ext mu" the two parts; IS_MONO_OVERRIDE,
# IS_D3_OVERRIDE, IS_MU_OVERRIDE replace the profile's lists of inertial numbers; MUS, ENS the
# extremes' mu_p and e_n (default "1e-4 0.9" and "0.1 0.99"; the 10:1 mix uses ENS_D3 of the
# profile, ENS_OVERRIDE_D3 replaces it: its e_n = 0.99 compaction is slow, docs/validation.md).
set -euo pipefail
BIN=${1:-build/bin}
OUT=${2:-validation/out}
PROFILE=${PROFILE:-budget}
SIZES=${SIZES:-"mono d3"}
CASES=${CASES:-"ext mu"}
mkdir -p "$OUT"
P=1000
RHO=2500
case $PROFILE in
  smoke)
    N_EXT=200; N_D3=1500; D3_BOX="--lx 0.22 --ly 0.22 --margin 0.05"
    N_MU=300; MU_BOX=""
    IS_MONO="0.1 1"; IS_MONO_E01=""; IS_D3="1"; ENS_D3="0.1"; IS_MU="0.1"
    strain_of() { echo 0.3; } ;;
  budget)
    N_EXT=200; N_D3=1500; D3_BOX="--lx 0.22 --ly 0.22 --margin 0.05"
    N_MU=900; MU_BOX="--lx 0.16 --ly 0.16"   # 8 d x 8 d, gap about 12 d
    IS_MONO="1 1e-2"; IS_MONO_E01="1e-3"; IS_D3="1"; ENS_D3="0.1"; IS_MU="0.3 0.1 0.03 0.01"
    strain_of() {  # extremes: strain 1, 3 at I = 1 (long dilatancy transient); mu(I): 4, 3 at I < 0.05, 2 at I < 0.02
      awk -v I="$1" -v kind="$2" 'BEGIN { if (kind == "ext") s = (I >= 0.5) ? 3.0 : 1.0;
                                           else s = (I < 0.02) ? 2.0 : (I < 0.05) ? 3.0 : 4.0; print s }'; } ;;
  steady)
    N_EXT=200; N_D3=1500; D3_BOX="--lx 0.22 --ly 0.22 --margin 0.05"
    N_MU=900; MU_BOX="--lx 0.16 --ly 0.16"
    IS_MONO="1 1e-3"; IS_MONO_E01=""; IS_D3="1 1e-3"; ENS_D3="0.1 0.99"; IS_MU=""
    KAPPA_D3_LOW=${KAPPA_D3_LOW:-1e3}; DT_FRAC_ELASTIC_D3=${DT_FRAC_ELASTIC_D3:-0.05}
    # e_n = 0.99 has no steady state at I = 1 (refused, bound 5): the 10:1 mix below the bound,
    # I:mu_p pairs as the mono evidence of run-steady-bound.sh (kappa 1e4, t_c/50, strain 30).
    BELOW_D3=${BELOW_D3:-"0.5:0.9 0.2:1e-4"}
    strain_of() { awk -v I="$1" -v size="${3:-}" -v s1="${STRAIN_I1:-10}" -v sd="${STRAIN_LOW_D3:-1}" -v sm="${STRAIN_LOW_MONO:-2}" \
                    'BEGIN { print (I >= 0.5) ? s1 : (size == "d3") ? sd : sm }'; } ;;
  full)
    N_EXT=2000; N_D3=16000; D3_BOX=""
    N_MU=4000; MU_BOX="--lx 0.3 --ly 0.3"
    IS_MONO="1e-3 1"; IS_MONO_E01=""; IS_D3="1e-3 1"; ENS_D3="0.1 0.99"; IS_MU="1e-3 3e-3 1e-2 3e-2 0.1 0.3"
    strain_of() { echo 6.0; } ;;
  *) echo "run-validation.sh: error: PROFILE must be smoke, budget, steady or full, got '$PROFILE'" >&2; exit 2 ;;
esac
KAPPA_MONO_SET=${KAPPA_MONO:-}
MUS=${MUS:-"1e-4 0.9"}; ENS=${ENS:-"0.1 0.99"}; ENS_D3=${ENS_OVERRIDE_D3:-${ENS_D3}}
IS_MONO=${IS_MONO_OVERRIDE:-$IS_MONO}; IS_D3=${IS_D3_OVERRIDE:-$IS_D3}; IS_MU=${IS_MU_OVERRIDE:-$IS_MU}
KAPPA_MONO=${KAPPA_MONO:-1e3}
# Mono extremes: kappa = 1e3, but 1e4 at I >= 0.5, where a sheared gas of elastic grains hits the
# plate at up to rate H and overlaps the plate by more than half a radius at kappa = 1e3
# (docs/validation.md); KAPPA_MONO, when set, applies to every mono run.
kappa_ext_mono() { if [ -n "${KAPPA_MONO_SET:-}" ]; then echo "$KAPPA_MONO"; else awk -v I="$1" 'BEGIN { print (I >= 0.5) ? "1e4" : "1e3" }'; fi; }
KAPPA_D3=${KAPPA_D3:-1e4}
# The 10:1 mix: KAPPA_D3 (1e4), or KAPPA_D3_LOW below I = 0.5 when the profile sets it (steady:
# 1e3, the quick sweep's stiffness; the collision overlap is tiny at I = 1e-3).
kappa_ext_d3() { if [ -n "${KAPPA_D3_LOW:-}" ]; then awk -v I="$1" -v hi="$KAPPA_D3" -v lo="$KAPPA_D3_LOW" 'BEGIN { print (I >= 0.5) ? hi : lo }'; else echo "$KAPPA_D3"; fi; }

gen() {  # gen NAME N -> diameters file
  local f="$OUT/diam-$1-$2.tsv"
  if [ ! -s "$f" ]; then
    case $1 in
      mono) "$BIN/gsd-gen" --dist mono --diameter 0.02 -n "$2" --seed 1 -o "$f" ;;
      d3)   "$BIN/gsd-gen" --dist D3 --eta 2 --dmin 0.01 --dmax 0.1 -n "$2" --seed 1 -o "$f" ;;
    esac
  fi
  echo "$f"
}

daw() { awk -F'\t' '/^#/ {next} $1=="d" {next} {v=$1*$1*$1; s+=v; sd+=$1*v} END {printf "%.10g", sd/s}' "$1"; }

run_case() {  # run_case NAME DIAMFILE I MU EN KAPPA STRAIN [EXTRA FLAGS]
  local name=$1 diam=$2 I=$3 mu=$4 en=$5 kappa=$6 strain=$7 extra=${8:-}
  local tsv="$OUT/$name.tsv"
  if [ -s "$tsv" ] && [ -f "$OUT/$name.done" ]; then return 0; fi
  local d; d=$(daw "$diam")
  local rate; rate=$(awk -v I="$I" -v P=$P -v r=$RHO -v d="$d" 'BEGIN {printf "%.10g", I*sqrt(P/r)/d}')
  local rc=0 t0; t0=$(date +%s)
  # shellcheck disable=SC2086
  "$BIN/shear-sim" --diameters "$diam" --pressure $P --rate "$rate" --mu "$mu" --en "$en" \
    --kappa "$kappa" --strain "$strain" --output-every 0.02 --run-id "$name" --tsv --quiet \
    --checkpoint "$OUT/$name.ckpt" $extra >"$tsv.tmp" 2>"$OUT/$name.err" || rc=$?
  mv "$tsv.tmp" "$tsv"
  echo "$rc $(( $(date +%s) - t0 ))" >"$OUT/$name.done"
}

summarise() {  # one row per case: exit code, largest overlap, energy residual, means over 2nd half
  printf 'case\texit\twall_s\tI\tkappa\tcollision_overlap_estimate\tmax_overlap\tenergy_residual\tmu_eff\tmu_eff_err\tphi_s\tphi_s_err\tshear_rate_measured_over_rate\tsigma_n_over_P\tkinetic_share\tparticle_steps_per_s\n' >"$OUT/summary.tsv"
  for done in "$OUT"/*.done; do
    local name; name=$(basename "$done" .done)
    local rc ws; read -r rc ws <"$done"
    awk -F'\t' -v name="$name" -v rc="$rc" -v ws="${ws:-nan}" -v errf="$OUT/$name.err" -v P=$P -v rho=$RHO '
      /^# / { k=$0; sub(/^# /,"",k); v=k; sub(/:.*/,"",k); sub(/^[^:]*: /,"",v); attr[k]=v; next }
      /^#/ {next}
      !hdr {for (k=1;k<=NF;k++) c[$k]=k; hdr=1; next}
      { n_all++; S[n_all]=$c["strain"]; MU[n_all]=$c["mu_eff"]; PHI[n_all]=$c["phi_s"]; G[n_all]=$c["shear_rate_measured"]
        SN[n_all]=$c["sigma_n"]; KZ[n_all]=$c["sigma_kin_zz"]
        W[n_all]=$c["plate_work"]; D[n_all]=$c["energy_dissipated"]; E[n_all]=$c["kinetic_energy"]+$c["elastic_energy"]
        if ($c["max_overlap"]+0 > mo) mo=$c["max_overlap"]+0 }
      function blockerr(A, a, b,   nb, L, k, j, m, s, s2, x) {  # standard error from 4 blocks
        nb=4; L=int((b-a+1)/nb); if (L < 1) return "nan"
        s=0; s2=0
        for (k=0;k<nb;k++) { m=0; for (j=a+k*L;j<a+(k+1)*L;j++) m+=A[j]; m/=L; s+=m; s2+=m*m }
        x=(s2-s*s/nb)/(nb-1); return sqrt(x>0?x:0)/sqrt(nb) }
      END { sps="nan"
            while ((getline line < errf) > 0) if (line ~ /particle-steps\/s/) { split(line, parts, ", "); sps=parts[2]; sub(/ particle-steps\/s/,"",sps) }
            rate=attr["rate"]; daw=attr["d_aw"]; I=rate*daw*sqrt(rho/P)
            if (n_all < 4) { printf "%s\t%s\t%s\t%.4g\t%s\t%s\tnan\tnan\tnan\tnan\tnan\tnan\tnan\tnan\tnan\t%s\n", name, rc, ws, I, attr["kappa"], attr["collision_overlap_estimate"], sps; exit }
            half=S[n_all]/2; i0=0; for (k=1;k<=n_all;k++) if (S[k] >= half) { i0=k; break }
            n=0; mu=0; phi=0; g=0; sn=0; kz=0
            for (k=i0;k<=n_all;k++) { n++; mu+=MU[k]; phi+=PHI[k]; g+=G[k]; sn+=SN[k]; kz+=KZ[k] }
            Wd=W[n_all]-W[i0]; res=(Wd-(E[n_all]-E[i0])-(D[n_all]-D[i0]))/Wd
            est=attr["collision_overlap_estimate"]; if (est=="") est="nan"
            printf "%s\t%s\t%s\t%.4g\t%s\t%s\t%.4g\t%.3g\t%.4g\t%.2g\t%.4g\t%.2g\t%.4g\t%.4g\t%.3g\t%s\n", name, rc, ws, I, attr["kappa"], est, mo, res,
                   mu/n, blockerr(MU,i0,n_all), phi/n, blockerr(PHI,i0,n_all), g/n/rate, sn/n/P, kz/(sn+kz), sps }' \
      "$OUT/$name.tsv" >>"$OUT/summary.tsv"
  done
}

case " $CASES " in *" ext "*)
  for I in $IS_MONO; do
    case " $SIZES " in *" mono "*)
      for mu in $MUS; do for en in $ENS; do
        run_case "ext-mono-I$I-mu$mu-en$en" "$(gen mono $N_EXT)" "$I" "$mu" "$en" "$(kappa_ext_mono "$I")" "$(strain_of "$I" ext)"
      done; done ;;
    esac
  done
  for I in $IS_MONO_E01; do  # low I: e_n = 0.1 only (budget)
    case " $SIZES " in *" mono "*)
      for mu in $MUS; do
        run_case "ext-mono-I$I-mu$mu-en0.1" "$(gen mono $N_EXT)" "$I" "$mu" 0.1 "$(kappa_ext_mono "$I")" "$(strain_of "$I" ext)"
      done ;;
    esac
  done
  for I in $IS_D3; do
    case " $SIZES " in *" d3 "*)
      for mu in $MUS; do for en in $ENS_D3; do
        dtf=""; if [ -n "${DT_FRAC_ELASTIC_D3:-}" ] && awk -v e="$en" 'BEGIN { exit !(e >= 0.9) }'; then dtf="--dt-frac $DT_FRAC_ELASTIC_D3"; fi
        run_case "ext-d3-I$I-mu$mu-en$en" "$(gen d3 $N_D3)" "$I" "$mu" "$en" "$(kappa_ext_d3 "$I")" "$(strain_of "$I" ext d3)" "$D3_BOX $dtf"
      done; done ;;
    esac
  done
  for c in ${BELOW_D3:-}; do
    case " $SIZES " in *" d3 "*)
      run_case "ext-d3-I${c%%:*}-mu${c##*:}-en0.99" "$(gen d3 $N_D3)" "${c%%:*}" "${c##*:}" 0.99 "$KAPPA_D3" "${STRAIN_BELOW:-30}" "$D3_BOX" ;;
    esac
  done ;;
esac
case " $CASES " in *" mu "*)
  for I in $IS_MU; do
    run_case "muI-mono-I$I" "$(gen mono $N_MU)" "$I" 0.3 0.5 $KAPPA_MONO "$(strain_of "$I" mu)" "$MU_BOX"
  done ;;
esac
verdicts() {  # steady-extract's plateau of every finished run -> OUT/steady.tsv
  printf 'case\tsteady\tplateau_start\tn_eff\tphi_s\tphi_s_err\tmu_eff\tmu_eff_err\tZ_c\tsigma_n_over_P\n' >"$OUT/steady.tsv"
  for done in "$OUT"/*.done; do
    local name; name=$(basename "$done" .done)
    "$BIN/steady-extract" --min-n-eff 8 "$OUT/$name.tsv" 2>/dev/null | awk -F'\t' -v name="$name" -v P=$P '
      /^#/ {next} !hdr {for (k=1;k<=NF;k++) c[$k]=k; hdr=1; next}
      { printf "%s\t%s\t%.3g\t%.3g\t%.4g\t%.2g\t%.4g\t%.2g\t%.3g\t%.3g\n", name, $c["steady"], $c["plateau_start"], $c["n_eff"],
               $c["phi_s"], $c["phi_s_err"], $c["mu_eff"], $c["mu_eff_err"], $c["Z_c"], $c["sigma_n"]/P }' >>"$OUT/steady.tsv" \
      || printf '%s\tnan\tnan\tnan\tnan\tnan\tnan\tnan\tnan\tnan\n' "$name" >>"$OUT/steady.tsv"
  done
}

summarise
verdicts
column -t -s $'\t' "$OUT/summary.tsv"
column -t -s $'\t' "$OUT/steady.tsv"
